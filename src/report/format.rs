//! The formats a run's report is written in, one row each: a new format is one file with its
//! pure renderer plus one row here.

use super::envelope::Envelope;
use super::model::Report;
use super::{csv, html, junit, svg};

/// A file format a run's report is written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// The report itself, in its envelope.
    Json,
    /// One row per check.
    Csv,
    /// The p-values of every check, both tails.
    Svg,
    /// One self-contained page: summary, every check, the figures, the rerun command.
    Html,
    /// JUnit XML, one test case per check, for CI systems' test views (`--junit PATH`).
    Junit,
}

impl Format {
    /// Every format, the main document first.
    pub const ALL: &[Format] = &[
        Format::Json,
        Format::Csv,
        Format::Svg,
        Format::Html,
        Format::Junit,
    ];

    /// The formats written beside the JSON report (`report.csv`, `report.svg`,
    /// `report.html`), in the order they are written (the JSON comes last, so a complete JSON
    /// means complete side files). JUnit is written only where `--junit` says.
    pub const SIDE_FILES: &[Format] = &[Format::Csv, Format::Svg, Format::Html];

    /// The file extension.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Json => "json",
            Format::Csv => "csv",
            Format::Svg => "svg",
            Format::Html => "html",
            Format::Junit => "xml",
        }
    }

    /// The report in this format; `None` when the format has nothing to show (an SVG of a
    /// run without p-values).
    pub fn render(self, report: &Report, envelope: &Envelope) -> Option<String> {
        match self {
            Format::Json => Some(envelope.wrap(report).to_json()),
            Format::Csv => Some(csv::render(report)),
            Format::Svg => svg::pvalues(report),
            Format::Html => Some(html::run(report, envelope)),
            Format::Junit => Some(junit::render(report, envelope)),
        }
    }
}
