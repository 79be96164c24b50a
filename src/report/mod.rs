//! Reports: the [`Report`] model (inside the [`envelope`] it *is* the JSON schema) and its
//! writers. Writers are pure (data → bytes); the only I/O is [`json::write_atomic`], which
//! writes a temporary file and renames it, so a reader never sees half a report.
//!
//! The formats a run is written in are the rows of [`Format`]: a new format is one file with
//! its pure renderer plus one row here.

pub mod console;
pub mod csv;
pub mod envelope;
pub mod json;
pub mod model;
pub mod plots;
pub mod svg;

pub use envelope::{Document, Envelope, SCHEMA_VERSION, Tool};
pub use model::{
    CheckReport, Correction, FamilyGate, GeneratorReport, Replication, Report, Summary,
};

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
