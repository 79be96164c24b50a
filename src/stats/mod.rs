//! Distributions and p-values: every verdict rests on these numbers.
//!
//! Each routine states its method, its regime and its measured accuracy against the
//! high-precision references in `fixtures/reference/`.
//!
//! # Layout
//! Dependencies between the files point one way. At the bottom, [`consts`] (mathematical
//! constants) and [`kernels`] (numerical kernels shared by several distributions), with
//! [`pvalue`] on them. [`special`] (ln Γ, incomplete gamma ratios, erfc) carries [`chi2`]
//! and [`discrete`]. For Kolmogorov–Smirnov: [`kolmogorov`] (the limit) and [`smirnov`]
//! (the one-sided statistic) carry [`ks::method`], which [`ks_table`] builds on;
//! [`ks_perron`] needs only the kernels; [`ks`] chooses among all of them, and [`tables`]
//! prints from [`kolmogorov`] and [`ks`]. [`ecdf`] stands alone.

pub mod chi2;
pub mod consts;
pub mod discrete;
pub mod ecdf;
pub mod kernels;
pub mod kolmogorov;
pub mod ks;
pub mod ks_perron;
pub mod ks_table;
pub mod pvalue;
pub mod smirnov;
pub mod special;
pub mod tables;
pub(crate) mod wide;

pub use pvalue::{Band, Bands, PValue};
