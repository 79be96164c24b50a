//! The one integration-test binary (one link on a 2-core machine); each module tests one area.

mod battery;
mod battery_structure;
mod battery_uniformity;
mod bench_scenes;
mod chi2;
mod cli;
mod common;
mod examples;
mod generators;
mod ks;
mod layers;
mod readme;
mod reference_values;
mod samplers;
mod scenes;
mod spectral;
mod theory;
