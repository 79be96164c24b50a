//! Distributions and p-values: every verdict rests on these numbers.
//!
//! Each routine states its method, its regime and its measured accuracy against the
//! high-precision references in `fixtures/reference/`.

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

pub use pvalue::{Band, Bands, PValue};
