//! The formats a run's report is written in, one row each: a new format is one file with its
//! pure renderer plus one row here.

use super::envelope::Envelope;
use super::model::Report;
use super::{csv, svg};

/// A file format a run's report is written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// The report itself, in its envelope.
    Json,
    /// One row per check.
    Csv,
    /// The p-values of every check, both tails.
    Svg,
}

impl Format {
    /// Every format, the main document first.
    pub const ALL: &[Format] = &[Format::Json, Format::Csv, Format::Svg];

    /// The formats written beside the JSON report (`report.csv`, `report.svg`), in the order
    /// they are written (the JSON comes last, so a complete JSON means complete side files).
    pub const SIDE_FILES: &[Format] = &[Format::Csv, Format::Svg];

    /// The file extension.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Json => "json",
            Format::Csv => "csv",
            Format::Svg => "svg",
        }
    }

    /// The report in this format; `None` when the format has nothing to show (an SVG of a
    /// run without p-values).
    pub fn render(self, report: &Report, envelope: &Envelope) -> Option<String> {
        match self {
            Format::Json => Some(envelope.wrap(report).to_json()),
            Format::Csv => Some(csv::render(report)),
            Format::Svg => svg::pvalues(report),
        }
    }
}
