//! The `dist` and `table` commands: our distributions and tables as JSON, CSV or text, so
//! anyone can check the numbers behind a verdict against their own tools.

use super::output::{self, Target};
use crate::cmd::args::{DistArgs, DistKind, TableArgs, TableFormat, TableKind};
use rngharness::report::Envelope;
use rngharness::stats::{PValue, chi2, discrete, kolmogorov, ks, smirnov, tables};
use rngharness::{Error, Result};
use schemars::JsonSchema;
use serde::Serialize;

/// A distribution's parameters and the point it is evaluated at, as given on the command
/// line (fields in alphabetical order, the order the document has always had).
#[derive(Debug, Clone, Copy, Serialize, JsonSchema)]
#[serde(untagged)]
pub enum DistParams {
    /// `ks` and `smirnov`: the statistic d of n points.
    Sample {
        /// The statistic D_n (or D_n^+).
        d: f64,
        /// The number of points.
        n: u64,
    },
    /// `kolmogorov`: the point x of H(x).
    Point {
        /// The point.
        x: f64,
    },
    /// `chi2`: the point x with df degrees of freedom.
    Chi2 {
        /// Degrees of freedom.
        df: f64,
        /// The point.
        x: f64,
    },
    /// `poisson`: k events of mean λ.
    Poisson {
        /// The count.
        k: u64,
        /// The mean.
        lambda: f64,
    },
    /// `binomial`: k successes in n trials of probability p.
    Binomial {
        /// The count.
        k: u64,
        /// The trials.
        n: u64,
        /// The success probability.
        p: f64,
    },
}

/// What `dist` prints.
#[derive(Debug, Serialize, JsonSchema)]
pub struct DistValue {
    /// The distribution's name.
    pub distribution: &'static str,
    /// Its parameters and the point.
    pub params: DistParams,
    /// The lower tail, P(X ≤ x).
    pub cdf: f64,
    /// The upper tail (P(X ≥ x); for continuous laws equal to P(X > x)).
    pub sf: f64,
    /// ln cdf (finite where cdf underflows).
    pub ln_cdf: f64,
    /// ln sf (finite where sf underflows).
    pub ln_sf: f64,
    /// log10 sf.
    pub log10_sf: f64,
    /// log10 cdf.
    pub log10_cdf: f64,
    /// How the tails are meant.
    pub convention: &'static str,
}

fn from_logs(
    distribution: &'static str,
    params: DistParams,
    ln_cdf: f64,
    ln_sf: f64,
    convention: &'static str,
) -> DistValue {
    let l10 = std::f64::consts::LN_10;
    DistValue {
        distribution,
        params,
        cdf: ln_cdf.exp(),
        sf: ln_sf.exp(),
        ln_cdf,
        ln_sf,
        log10_sf: ln_sf / l10,
        log10_cdf: ln_cdf / l10,
        convention,
    }
}

/// From values and logs each computed directly ([cdf, sf], [ln cdf, ln sf]).
fn from_values(
    distribution: &'static str,
    params: DistParams,
    values: [f64; 2],
    logs: [f64; 2],
    convention: &'static str,
) -> DistValue {
    DistValue {
        cdf: values[0],
        sf: values[1],
        ..from_logs(distribution, params, logs[0], logs[1], convention)
    }
}

fn from_pvalue(
    distribution: &'static str,
    params: DistParams,
    p: PValue,
    convention: &'static str,
) -> DistValue {
    from_logs(
        distribution,
        params,
        p.ln_one_minus_p(),
        p.ln_p(),
        convention,
    )
}

/// Evaluate one distribution.
pub fn evaluate(kind: &DistKind) -> Result<DistValue> {
    const CONT: &str = "continuous: cdf = P(X <= x), sf = P(X >= x) = 1 - cdf";
    const DISC: &str = "discrete: cdf = P(X <= k), sf = P(X >= k); both include the atom at k";
    Ok(match *kind {
        DistKind::Ks { n, d } => {
            // The values themselves, not exp of their logs (which would carry |ln p|·ε),
            // and the log of a tail near 1 from the small tail's value.
            from_values(
                "ks",
                DistParams::Sample { d, n },
                [ks::cdf(n, d)?, ks::sf(n, d)?],
                [ks::ln_cdf(n, d)?, ks::ln_sf(n, d)?],
                CONT,
            )
        }
        DistKind::Kolmogorov { x } => {
            if !(x >= 0.0 && x.is_finite()) {
                return Err(Error::invalid(
                    "dist kolmogorov --x",
                    format!("must be a finite x ≥ 0, got {x}"),
                ));
            }
            from_logs(
                "kolmogorov",
                DistParams::Point { x },
                kolmogorov::ln_cdf(x),
                kolmogorov::ln_sf(x),
                CONT,
            )
        }
        DistKind::Smirnov { n, d } => from_values(
            "smirnov",
            DistParams::Sample { d, n },
            [smirnov::cdf(n, d)?, smirnov::sf(n, d)?],
            [smirnov::ln_cdf(n, d)?, smirnov::ln_sf(n, d)?],
            CONT,
        ),
        DistKind::Chi2 { df, x } => {
            if x.is_infinite() {
                return Err(Error::invalid(
                    "dist chi2 --x",
                    format!("must be a finite x ≥ 0, got {x}"),
                ));
            }
            let (ln_cdf, ln_sf) = chi2::ln_tails(df, x)?;
            from_logs("chi2", DistParams::Chi2 { df, x }, ln_cdf, ln_sf, CONT)
        }
        DistKind::Poisson { lambda, k } => {
            if lambda.is_nan() || lambda <= 0.0 {
                return Err(Error::invalid(
                    "dist poisson --lambda",
                    format!("must be > 0, got {lambda}"),
                ));
            }
            let p = discrete::poisson_pvalue(lambda, k)?;
            from_pvalue("poisson", DistParams::Poisson { k, lambda }, p, DISC)
        }
        DistKind::Binomial { n, p, k } => {
            let pv = discrete::binomial_pvalue(n, p, k)?;
            from_pvalue("binomial", DistParams::Binomial { k, n, p }, pv, DISC)
        }
    })
}

/// `rngharness dist …`: the value as JSON, on stdout or in `--json PATH`.
pub fn dist_command(args: &DistArgs) -> Result<u8> {
    let v = evaluate(&args.which)?;
    let target = Target::resolve(Some(&args.json), std::path::Path::new("."), String::new);
    target.write(&Envelope::new("dist").wrap(&v).to_json())?;
    Ok(0)
}

/// Parse `1..40` (inclusive) or `10,20,50`.
pub fn parse_ns(text: &str) -> Result<Vec<u64>> {
    let bad = |why: &str| Error::invalid("table --n", format!("`{text}`: {why}"));
    if let Some((a, b)) = text.split_once("..") {
        let a: u64 = a
            .trim()
            .parse()
            .map_err(|_| bad("not a range like 1..40"))?;
        let b: u64 = b
            .trim()
            .parse()
            .map_err(|_| bad("not a range like 1..40"))?;
        if a == 0 || b < a || b - a > 100_000 {
            return Err(bad("need 1 ≤ from ≤ to, at most 100000 rows"));
        }
        return Ok((a..=b).collect());
    }
    text.split(',')
        .map(|t| {
            t.trim()
                .parse::<u64>()
                .map_err(|_| bad("not a list of sample sizes"))
        })
        .collect()
}

/// `rngharness table …`: the table on stdout.
pub fn table_command(args: &TableArgs) -> Result<u8> {
    output::stdout(&table_text(args)?)?;
    Ok(0)
}

/// The rendered table: text, CSV, or JSON in its envelope.
fn table_text(args: &TableArgs) -> Result<String> {
    match args.which {
        TableKind::Kolmogorov => {
            let t = tables::kolmogorov_table();
            Ok(match args.format {
                TableFormat::Text => t.to_text(),
                TableFormat::Csv => t.to_csv(),
                TableFormat::Json => Envelope::new("table")
                    .wrap(&tables::Table::Kolmogorov(t))
                    .to_json(),
            })
        }
        TableKind::KsCritical => {
            let ns = parse_ns(&args.n)?;
            let t = tables::ks_critical_table(&ns, &args.alpha)?;
            Ok(match args.format {
                TableFormat::Text => t.to_text(),
                TableFormat::Csv => t.to_csv(),
                TableFormat::Json => Envelope::new("table")
                    .wrap(&tables::Table::KsCritical(t))
                    .to_json(),
            })
        }
    }
}
