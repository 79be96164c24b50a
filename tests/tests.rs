//! The one integration-test binary (one link on a 2-core machine); each module tests one area.

mod accuracy_points;
mod battery;
mod battery_structure;
mod battery_uniformity;
mod bench_scenes;
mod calibration;
mod chi2;
mod cli;
mod common;
mod examples;
mod fuzz;
mod gating;
mod generators;
mod hashes;
mod interstream;
mod ks;
mod layers;
mod numbers;
mod readme;
mod reference_values;
mod samplers;
mod scenes;
mod spectral;
mod theory;
mod trust;
