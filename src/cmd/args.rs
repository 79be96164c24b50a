//! Command-line types (clap derive). No logic here: `commands` carries them out.

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// clap's value parser for a count option: the one number syntax of
/// [`rngharness::spec::parse_count`] (decimal, `0x…`, `2^k±d`, `1e6`). clap names the option
/// in its message and exits 2.
fn count(s: &str) -> Result<u64, String> {
    rngharness::spec::parse_count(s, "count").map_err(|e| match e {
        rngharness::Error::InvalidParameter { problem, .. } => problem,
        e => e.to_string(),
    })
}

/// [`count`] for an option held in a `usize`.
fn count_usize(s: &str) -> Result<usize, String> {
    usize::try_from(count(s)?).map_err(|_| format!("`{s}` is too large"))
}

/// What `--help` says of a bare `rngharness` (clap's `about` shows only the first line).
const BARE: &str = "With no command, `rngharness` runs the default job: `rngharness run`, the \
smoke profile on MINSTD, RANDU and MT19937, writing reports/smoke-minstd-randu-mt19937.json \
(exit 0 when the known-bad generators failed and MT19937 passed).";

/// Statistical test harness for random number generators and Monte Carlo samplers.
///
/// With no command, runs the default profile on the embedded default set of generators
/// (MINSTD, RANDU, MT19937) and writes `reports/`.
#[derive(Debug, Parser)]
#[command(name = "rngharness", version, about, long_about = None, after_help = BARE)]
pub struct Cli {
    /// What to do (default: `run`).
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run checks on one or more generators and write a report.
    Run(RunArgs),
    /// Write a generator's words or uniforms to stdout (to pipe into other tools).
    Gen(GenArgs),
    /// List every generator, check and profile with a one-line description.
    List(ListArgs),
    /// Plan the checks a path-tracing scene needs (draws, dimensions, period, lattice,
    /// samplers) and list what is skipped and why.
    Plan(PlanArgs),
    /// Run time against error on path-tracing estimators with known answers.
    Bench(BenchArgs),
    /// Render the comparison pictures (MINSTD vs MT19937 per-pixel seeding at equal samples;
    /// uniform vs cosine sampling at equal time) as PNGs.
    Render(RenderArgs),
    /// A source over a square raster as a PNG and its 2-D power spectrum (a renderer's noise).
    Noise(NoiseArgs),
    /// Test a Monte Carlo warp (built-in or samples from a file) against its exact pdf.
    Sampler(SamplerArgs),
    /// The spectral test of LCGs and lattice plots of any generator (pairs, triples, S_t).
    Lattice(LatticeArgs),
    /// Evaluate a distribution (cdf, sf and their logs) as JSON, to compare with other tools.
    Dist(DistArgs),
    /// Print a table: the Kolmogorov distribution H(x) or finite-n KS critical values.
    Table(TableArgs),
    /// Print a shell completion script on stdout (`rngharness completions bash >
    /// ~/.local/share/bash-completion/completions/rngharness`).
    Completions(CompletionsArgs),
    /// Print the man page (roff) on stdout (`rngharness man > rngharness.1`).
    Man,
    /// Print the JSON Schema of a command's JSON documents (as committed under `schema/`).
    Schema(SchemaArgs),
    /// Compare two run reports check by check; exit 1 when a check that passed now fails.
    Compare(CompareArgs),
    /// Join the shards of a sharded run (`run --shard i/N`) into one run report.
    Merge(MergeArgs),
}

/// `merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The shards' JSON reports, every index of the run once, in any order.
    #[arg(required = true, value_name = "REPORT")]
    pub reports: Vec<PathBuf>,
    /// Write the merged run report here (`-`: stdout).
    #[arg(long)]
    pub json: Option<String>,
}

/// `schema`.
#[derive(Debug, Args)]
pub struct SchemaArgs {
    /// Which command's documents.
    #[arg(value_enum)]
    pub kind: SchemaKind,
}

/// The kinds of JSON document (the envelope's `kind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SchemaKind {
    /// `run` reports.
    Run,
    /// `sampler` reports.
    Sampler,
    /// `bench` reports.
    Bench,
    /// `plan` documents.
    Plan,
    /// `lattice` reports (envelope typed, body open).
    Lattice,
    /// `dist` values (envelope typed, body open).
    Dist,
    /// `table --format json` (envelope typed, body open).
    Table,
    /// `render` summaries (envelope typed, body open).
    Render,
    /// `noise` summaries.
    Noise,
    /// A progressive run's checkpoint state (`REPORT.state.json`, read by `run --resume`).
    #[value(name = "run-state")]
    RunState,
    /// `compare` reports.
    Compare,
}

/// `compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// The earlier run's JSON report.
    pub old: PathBuf,
    /// The later run's JSON report.
    pub new: PathBuf,
    /// Write the comparison as JSON here (`-`: stdout, the text then goes to stderr).
    #[arg(long)]
    pub json: Option<String>,
    /// Write the comparison as an HTML page here.
    #[arg(long, value_name = "PATH")]
    pub html: Option<PathBuf>,
}

/// `completions`.
#[derive(Debug, Args)]
pub struct CompletionsArgs {
    /// The shell.
    #[arg(value_enum)]
    pub shell: clap_complete::Shell,
}

/// `render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// Image side in pixels.
    #[arg(long, default_value_t = 256)]
    pub size: usize,
    /// Samples per pixel of the equal-sample images.
    #[arg(long, default_value_t = 16)]
    pub spp: u64,
    /// Seed of the global streams.
    #[arg(long, short = 's', default_value_t = 1)]
    pub seed: u64,
    /// Folder for the PNGs and the JSON summary.
    #[arg(long, default_value = "reports")]
    pub out: PathBuf,
}

/// `noise`.
#[derive(Debug, Args)]
pub struct NoiseArgs {
    /// The source (e.g. `hash:pcg3d@raster=512x512`, `family:minstd@seq=1,streams=2^18`).
    pub spec: String,
    /// Picture side in pixels.
    #[arg(long, default_value_t = 512)]
    pub size: usize,
    /// Seed of the source (a hash's first frame).
    #[arg(long, short = 's', default_value_t = 0)]
    pub seed: u64,
    /// Folder for the PNGs and the JSON summary.
    #[arg(long, default_value = "reports")]
    pub out: PathBuf,
}

/// `plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// A built-in scene (fullhd-64spp, deep-bounces, tiny) or a scene file (TOML).
    #[arg(long)]
    pub scene: String,
    /// Write the plan as JSON here (`-` for stdout; the text then goes to stderr).
    #[arg(long)]
    pub json: Option<String>,
}

/// Which lattice pictures to draw.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum LatticePlot {
    /// Pairs (full square and zoomed) and triples.
    #[default]
    All,
    /// Pairs only.
    Pairs,
    /// Triples only.
    Triples,
    /// No pictures.
    None,
}

/// `lattice`.
#[derive(Debug, Args)]
pub struct LatticeArgs {
    /// Generator specs; S_t is plotted for all the LCGs among them side by side.
    #[arg(required = true)]
    pub specs: Vec<String>,
    /// Dimensions of the spectral test: `2..T` or `T` (2 ≤ T ≤ 24).
    #[arg(long, default_value = "2..8")]
    pub dims: String,
    /// Tuples of every L-th output (the lattice of a^L mod m).
    #[arg(long, default_value_t = 1)]
    pub stride: u64,
    /// Lag k of the plotted pairs (u_n, u_{n+k}) and triples.
    #[arg(long, default_value_t = 1)]
    pub lag: usize,
    /// Pictures to draw.
    #[arg(long, value_enum, default_value_t)]
    pub plot: LatticePlot,
    /// Seed of the plotted stream (default 12345).
    #[arg(long, short = 's')]
    pub seed: Option<u64>,
    /// Folder for the JSON and SVG files.
    #[arg(long, default_value = "reports")]
    pub out: PathBuf,
    /// Write the JSON here instead of under --out; `-` writes it to stdout (the table then
    /// goes to stderr).
    #[arg(long)]
    pub json: Option<String>,
    /// Also write the HTML page here (it is always written under --out beside the JSON).
    #[arg(long, value_name = "PATH")]
    pub html: Option<PathBuf>,
}

/// `dist`.
#[derive(Debug, Args)]
pub struct DistArgs {
    /// Which distribution.
    #[command(subcommand)]
    pub which: DistKind,
    /// Write the JSON here instead of stdout (`-` is stdout).
    #[arg(long, global = true, default_value = "-")]
    pub json: String,
}

/// The distributions `dist` evaluates.
#[derive(Debug, Subcommand)]
pub enum DistKind {
    /// Two-sided Kolmogorov–Smirnov D_n, exact for finite n: P(D_n ≤ d), P(D_n ≥ d).
    Ks {
        /// Sample size n ≥ 1.
        #[arg(long, value_parser = count)]
        n: u64,
        /// The statistic d in [0, 1].
        #[arg(long, allow_hyphen_values = true)]
        d: f64,
    },
    /// The limiting Kolmogorov distribution H(x) = lim P(√n·D_n ≤ x).
    Kolmogorov {
        /// x ≥ 0.
        #[arg(long, allow_hyphen_values = true)]
        x: f64,
    },
    /// One-sided Smirnov D_n^+, exact: P(D_n^+ ≤ d), P(D_n^+ ≥ d).
    Smirnov {
        /// Sample size n ≥ 1.
        #[arg(long, value_parser = count)]
        n: u64,
        /// The statistic d in [0, 1].
        #[arg(long, allow_hyphen_values = true)]
        d: f64,
    },
    /// Chi-square with df degrees of freedom: P(X ≤ x), P(X > x).
    Chi2 {
        /// Degrees of freedom (> 0; need not be an integer).
        #[arg(long, allow_hyphen_values = true)]
        df: f64,
        /// x ≥ 0, finite.
        #[arg(long, allow_hyphen_values = true)]
        x: f64,
    },
    /// Poisson(λ): P(X ≤ k), P(X ≥ k) (both include the atom at k).
    Poisson {
        /// Mean λ > 0.
        #[arg(long, allow_hyphen_values = true)]
        lambda: f64,
        /// Observed count k.
        #[arg(long, value_parser = count)]
        k: u64,
    },
    /// Binomial(n, p): P(X ≤ k), P(X ≥ k) (both include the atom at k).
    Binomial {
        /// Trials n.
        #[arg(long, value_parser = count)]
        n: u64,
        /// Success probability p in [0, 1].
        #[arg(long, allow_hyphen_values = true)]
        p: f64,
        /// Observed count k.
        #[arg(long, value_parser = count)]
        k: u64,
    },
}

/// Table output formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum TableFormat {
    /// Aligned text.
    #[default]
    Text,
    /// CSV.
    Csv,
    /// JSON.
    Json,
}

/// `table`.
#[derive(Debug, Args)]
pub struct TableArgs {
    /// Which table.
    #[arg(value_enum)]
    pub which: TableKind,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: TableFormat,
    /// For `ks-critical`: the sample sizes, as a range `1..40` or a list `10,20,50`.
    #[arg(long, default_value = "1..40")]
    pub n: String,
    /// For `ks-critical`: the significance levels.
    #[arg(long, default_value = "0.1,0.05,0.01,0.001", value_delimiter = ',')]
    pub alpha: Vec<f64>,
}

/// The tables `table` prints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TableKind {
    /// H(x) for x from 0.20 to 3.00, with the critical values at α = 0.10, 0.05, 0.01, 0.001.
    Kolmogorov,
    /// Exact two-sided critical values of D_n for finite n.
    KsCritical,
}

/// When the run's exit status is 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum FailOn {
    /// Only failed checks.
    #[default]
    Fail,
    /// Suspect checks too.
    Suspect,
}

/// `run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Generator specs (see `rngharness list`); default: the profile's generators.
    pub specs: Vec<String>,
    /// Run only these checks (`id` or `id:key=value,…`); repeatable. Default: the profile's.
    #[arg(long = "check", short = 'c')]
    pub checks: Vec<String>,
    /// A built-in profile.
    #[arg(long, short = 'p')]
    pub profile: Option<String>,
    /// A profile file (TOML), instead of a built-in profile.
    #[arg(long, conflicts_with = "profile")]
    pub profile_file: Option<PathBuf>,
    /// Run exactly what a scene needs (built-in name or TOML file; see `plan`), on the
    /// scene's generator unless generators are named.
    #[arg(long, conflicts_with_all = ["profile", "profile_file", "checks"])]
    pub scene: Option<String>,
    /// Run seed: a number, or `random` (drawn from the OS and recorded). Default: the
    /// profile's seed.
    #[arg(long, short = 's')]
    pub seed: Option<String>,
    /// Folder for reports.
    #[arg(long, default_value = "reports")]
    pub out: PathBuf,
    /// Write the JSON report here instead of under --out; `-` writes it to stdout only.
    #[arg(long)]
    pub json: Option<String>,
    /// Also write the HTML page here (it is always written beside a JSON file under --out).
    #[arg(long, value_name = "PATH")]
    pub html: Option<PathBuf>,
    /// Also write JUnit XML here: one test case per check, for CI test views.
    #[arg(long, value_name = "PATH")]
    pub junit: Option<PathBuf>,
    /// Make suspect results fail the run too.
    #[arg(long, value_enum, default_value_t)]
    pub fail_on: FailOn,
    /// p below this (or above 1 − this) is suspect.
    #[arg(long, default_value_t = 1e-3)]
    pub suspect_below: f64,
    /// p below this (or above 1 − this) fails.
    #[arg(long, default_value_t = 1e-10)]
    pub fail_below: f64,
    /// Replicate a suspect check with this many fresh seeds: it fails if any replication is
    /// outside the pass band again, and passes if all pass.
    #[arg(long, default_value_t = 0)]
    pub replicate: u32,
    /// Family-wise gating: judge every p-value adjusted across the run (see --correction) and
    /// fail when the adjusted smaller tail is below ALPHA/2 (replaces the fixed bands).
    #[arg(long)]
    pub alpha: Option<f64>,
    /// The correction used with --alpha.
    #[arg(long, value_enum, default_value_t, requires = "alpha")]
    pub correction: Correction,
    /// End a `cmd:` or stdin source that sends no data for this many seconds, with an error
    /// naming it, instead of waiting for ever (default: no bound).
    #[arg(long, value_name = "SECONDS")]
    pub source_timeout: Option<f64>,
    /// Progressive run: read the source at doubling lengths from 2^25 bytes through the
    /// streaming battery, up to SIZE bytes (`64GB`, `1TB`, `2^33`; binary units, GB = 2^30)
    /// or `fail` (no limit), stopping at the first FAIL. Replaces the profile's checks.
    #[arg(long, value_name = "SIZE", conflicts_with_all = ["profile", "profile_file", "scene", "checks", "replicate"])]
    pub until: Option<String>,
    /// With `--until`: go on past the first failure.
    #[arg(long, requires = "until")]
    pub keep_going: bool,
    /// With `--until`: the streaming checks to run, from `rngharness list`'s stream
    /// accumulators. `+ID` adds one to the default battery, `-ID` takes one out, a list that
    /// opens with a bare `ID` replaces the battery, `all` chooses every one. Repeatable; the
    /// choice is recorded in the report and the checkpoint state.
    #[arg(
        long,
        visible_alias = "stream",
        value_name = "[+]ID[,ID...]",
        requires = "until",
        allow_hyphen_values = true
    )]
    pub accumulators: Vec<String>,
    /// Go on with an interrupted progressive run from the state its last checkpoint wrote
    /// (`REPORT.state.json` beside its report): same sources, seed, length and bands; the
    /// report is written where the first run's went (or to `--json`).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["specs", "until", "keep_going", "profile", "profile_file", "scene", "checks", "seed", "replicate"])]
    pub resume: Option<PathBuf>,
    /// Do share INDEX (from 0) of COUNT of the run, for `merge` to join: additive checks
    /// count their share of the run's streams, other checks run whole in one shard each, and
    /// a file source is split into COUNT byte ranges. With `--until SIZE`: SIZE/COUNT bytes of
    /// this shard's own substream, every checkpoint's counts kept for `merge`.
    #[arg(long, value_name = "INDEX/COUNT", conflicts_with_all = ["resume"])]
    pub shard: Option<String>,
    /// Threads, progress and summary.
    #[command(flatten)]
    pub console: ConsoleArgs,
}

/// Options shared by the long-running commands (`run`, `bench`): threads, progress bars and
/// the summary table.
#[derive(Args, Debug, Clone, Default)]
pub struct ConsoleArgs {
    /// Worker threads (default: all cores); 1 to 4 × the cores (at least 64).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// No progress bars on a terminal, and no line per finished check off one.
    #[arg(long)]
    pub no_progress: bool,
    /// Do not print the summary table or progress (the report paths are still printed).
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// Family-wise correction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum Correction {
    /// Holm's step-down (any dependence).
    #[default]
    Holm,
    /// Šidák (independent checks).
    Sidak,
}

/// How `gen` writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum GenFormat {
    /// Decimal words, one per line; the generator's words must fit in 32 bits.
    U32,
    /// Decimal words, one per line.
    U64,
    /// Uniforms in [0, 1), one per line, 17 significant digits (round-trips exactly).
    F64,
    /// Raw little-endian words: 4 bytes each for words up to 32 bits, else 8.
    Bin,
    /// Hexadecimal words, one per line.
    Hex,
}

/// `gen`.
#[derive(Debug, Args)]
pub struct GenArgs {
    /// The generator spec.
    pub spec: String,
    /// How many words.
    #[arg(long, short = 'n')]
    pub count: String,
    /// Output format.
    #[arg(long, short = 'f', value_enum, default_value = "u64")]
    pub format: GenFormat,
    /// Seed (default 12345).
    #[arg(long, short = 's')]
    pub seed: Option<u64>,
}

impl ConsoleArgs {
    /// Progress bars: on a terminal, unless `--no-progress`.
    pub fn show_progress(&self) -> bool {
        !self.no_progress && std::io::IsTerminal::is_terminal(&std::io::stderr())
    }

    /// Off a terminal, one line per finished check on stderr (a CI log's progress), unless
    /// `--no-progress` or `-q`.
    pub fn progress_lines(&self) -> bool {
        !self.no_progress && !self.quiet && !std::io::IsTerminal::is_terminal(&std::io::stderr())
    }

    /// `--jobs`, validated (`command` names the command in the error).
    pub fn jobs(&self, command: &str) -> rngharness::Result<Option<usize>> {
        rngharness::run::plan::check_jobs(self.jobs, command)
    }
}

/// `sampler --columns`: the sample file's columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum ColumnsArg {
    /// From the header, or from the number of fields (see the module docs).
    #[default]
    Auto,
    /// x, y, z.
    Xyz,
    /// θ, φ in radians.
    ThetaPhi,
    /// x, y on a planar domain (disk, square, triangle).
    Xy,
    /// x on the interval.
    X,
}

impl From<ColumnsArg> for rngharness::sampler::file::Columns {
    fn from(c: ColumnsArg) -> Self {
        use rngharness::sampler::file::Columns;
        match c {
            ColumnsArg::Auto => Columns::Auto,
            ColumnsArg::Xyz => Columns::Xyz,
            ColumnsArg::ThetaPhi => Columns::ThetaPhi,
            ColumnsArg::Xy => Columns::Xy,
            ColumnsArg::X => Columns::X,
        }
    }
}

/// `bench`: run time against error on estimators with known answers.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// The estimator scene, with a known answer: furnace, sky or lattice-trap (not a scene
    /// profile of `plan` / `run --scene`).
    #[arg(long)]
    pub scene: String,
    /// A generator spec (repeat for several). Default: mt19937, pcg32, minstd, randu.
    #[arg(long = "gen", short = 'g')]
    pub generators: Vec<String>,
    /// A strategy (repeat for several): uniform, cosine, uniform-rr, cosine-rr, plain.
    /// Default: all that apply to the scene.
    #[arg(long = "strategy")]
    pub strategies: Vec<String>,
    /// Independent seeds per point.
    #[arg(long, default_value_t = 32, value_parser = count_usize)]
    pub seeds: usize,
    /// Smallest number of paths per estimate.
    #[arg(long, default_value_t = 16, value_parser = count)]
    pub min_samples: u64,
    /// Largest number of paths per estimate (counts double from --min-samples).
    #[arg(long, default_value_t = 16384, value_parser = count)]
    pub max_samples: u64,
    /// Run seed.
    #[arg(long, short = 's', default_value_t = 1)]
    pub seed: u64,
    /// Folder for the JSON, CSV and SVG files.
    #[arg(long, default_value = "reports")]
    pub out: PathBuf,
    /// Write the JSON here instead of under --out; `-` writes it to stdout only.
    #[arg(long)]
    pub json: Option<String>,
    /// Also write the HTML page here (it is always written under --out beside the JSON).
    #[arg(long, value_name = "PATH")]
    pub html: Option<PathBuf>,
    /// Threads, progress and summary.
    #[command(flatten)]
    pub console: ConsoleArgs,
}

/// `sampler`: `rngharness sampler NAME [--gen SPEC] [--n N] [--seed S]`, or
/// `rngharness sampler --file samples.csv --pdf NAME`.
#[derive(Debug, Args)]
pub struct SamplerArgs {
    /// The built-in sampler (`cosine-hemisphere`, `ggx:alpha=0.1`, …; `--list` shows all).
    pub name: Option<String>,
    /// The generator driving the warp.
    #[arg(long = "gen", default_value = "mt19937")]
    pub generator: String,
    /// Points to draw (decimal, 2^k, or 1e6-style).
    #[arg(long, default_value = "1000000")]
    pub n: String,
    /// The generator's seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Samples written by another program (CSV or whitespace-separated text, NumPy .npy of
    /// <f4/<f8, or raw little-endian *.f32/*.f64; see --columns), tested against --pdf or
    /// --pdf-expr.
    #[arg(long, conflicts_with = "name")]
    pub file: Option<PathBuf>,
    /// The built-in whose pdf and marginals the file's samples are tested against.
    #[arg(long, requires = "file", conflicts_with = "pdf_expr")]
    pub pdf: Option<String>,
    /// The file's samples are tested against this pdf instead (with respect to the domain's
    /// measure), e.g. 'cos(theta)/pi'; variables theta, phi, x, y, z on spheres, x, y, r, phi
    /// on the disk, x, y on the square and triangle, x on the interval; pi. Its integral over
    /// the domain must be 1 to within 1e-10 (plus its stated quadrature error), else FAIL.
    #[arg(long, requires = "file", value_name = "EXPR", group = "user_law")]
    pub pdf_expr: Option<String>,
    /// The file's samples are tested against this tabulated pdf instead: rows of values,
    /// constant on the cells of the domain's chart (rows: z = cos θ bands on spheres, r² on
    /// the disk, x on the square and the interval; columns: φ/2π, or y); its integral
    /// must be 1 to within 1e-10, else FAIL.
    #[arg(long, requires = "file", value_name = "FILE", group = "user_law", conflicts_with_all = ["pdf", "pdf_expr"])]
    pub pdf_table: Option<PathBuf>,
    /// The domain of --pdf-expr or --pdf-table: hemisphere, sphere, disk (unit), square
    /// ([0,1]²), triangle ((0,0),(1,0),(0,1)), interval ([0,1]).
    #[arg(long, requires = "user_law", default_value = "hemisphere")]
    pub domain: String,
    /// Every row of --file ends in the sample's weight (BSDF-style samples: w = f·cos θ/pdf);
    /// a text header ending in `w` or `weight` says so too.
    #[arg(long, requires = "file")]
    pub weighted: bool,
    /// The f the weights must be f·|cos θ|/pdf of (f/pdf off the sphere): a BSDF value for
    /// the renderer's fixed outgoing direction, in the variables of --pdf-expr (a built-in
    /// --pdf with a known f, such as ggx-reflection, needs none).
    #[arg(long, requires = "file", value_name = "EXPR")]
    pub f_expr: Option<String>,
    /// Relative tolerance of a weight (plus 1e-6 absolute); any weight off by more fails.
    #[arg(long, default_value_t = 1e-4, value_name = "RTOL")]
    pub weight_tolerance: f64,
    /// The chi-square grid: N (N×N cells) or NAxNB; default about 2·n^0.4 cells in all.
    #[arg(long, value_name = "N|NAxNB")]
    pub resolution: Option<String>,
    /// p below this (or above 1 − this) is suspect (the same default as `run` and WarpTest).
    #[arg(long, default_value_t = 1e-3)]
    pub suspect_below: f64,
    /// p below this (or above 1 − this) fails (the same default as `run` and WarpTest).
    #[arg(long, default_value_t = 1e-10)]
    pub fail_below: f64,
    /// The file's columns: x,y,z; theta,phi (radians); x,y (disk); auto from a header or
    /// the field count.
    #[arg(long, value_enum, default_value_t = ColumnsArg::Auto)]
    pub columns: ColumnsArg,
    /// Output folder for the JSON and SVG files.
    #[arg(long, default_value = "reports")]
    pub out: PathBuf,
    /// Write the JSON report here instead (`-`: stdout; SVGs still go to --out).
    #[arg(long)]
    pub json: Option<String>,
    /// Also write the HTML page here (it is always written under --out beside the JSON).
    #[arg(long, value_name = "PATH")]
    pub html: Option<PathBuf>,
    /// Do not write SVG figures.
    #[arg(long)]
    pub no_svg: bool,
    /// Only the KS test of the marginals.
    #[arg(long, conflicts_with = "chi2_only")]
    pub ks_only: bool,
    /// Only the chi-square on the domain.
    #[arg(long)]
    pub chi2_only: bool,
    /// Instead of testing, write COUNT PIT words (u32 little-endian, the top 32 bits of each
    /// marginal's F(x)) to stdout, for `rngharness run stdin:u32le`.
    #[arg(long, value_name = "COUNT")]
    pub emit_pit: Option<String>,
    /// List the built-in samplers and controls.
    #[arg(long)]
    pub list: bool,
    /// No console summary.
    #[arg(long, short)]
    pub quiet: bool,
}

/// `list`: what is built in.
#[derive(Debug, Args)]
pub struct ListArgs {
    /// Print the README's catalog tables (Markdown) instead of the text listing.
    #[arg(long)]
    pub markdown: bool,
}
