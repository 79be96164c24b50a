//! Verdict policy: the one place where a run's outcomes become its verdicts and exit status.
//!
//! Below this module a check only classifies its own p-value into the [`Bands`] it was given
//! (pass, suspect, fail; replications of a suspect follow the same bands). Here, and nowhere
//! else, come the run-level rules, in this order:
//! 1. **self-test expectations**: the profile's default set says which generators are
//!    known-bad; each is marked with what it must do;
//! 2. **family-wise gate** (`--alpha A`): every p-value of the run is adjusted (Holm or
//!    Šidák) and a p-valued check fails exactly when its adjusted smaller tail is below A/2;
//! 3. **summary and exit status**: 0 nothing failed, 1 a check failed (or was suspect with
//!    `--fail-on suspect`), 2 the harness could not do its job (an error, or a check not run
//!    for lack of data); in a self-test, 1 when a generator did not do as expected, and 0
//!    when every one did and nothing errored; a failure outranks an error in both modes;
//! 4. **scene adequacy**: a requirement known from theory (period, equidistribution) that a
//!    scene's plan cannot meet fails the run even when every check passed.
//!
//! The other commands' statuses come from here too: [`sampler_exit`], [`lattice_exit`],
//! [`plan_exit`].
//!
//! [`Bands`]: crate::stats::Bands

use super::plan::{Expect, FamilyWise, Gate, RunPlan};
use crate::bench::BenchReport;
use crate::outcome::Verdict;
use crate::report::{FamilyGate, Report, Summary};
use crate::scene::Plan;

/// Apply every run-level rule to a finished run, in the order of the module docs.
pub fn finish(report: &mut Report, plan: &RunPlan) {
    for (g, s) in report.generators.iter_mut().zip(&plan.sources) {
        g.expected = s.expect.map(|e| {
            match e {
                Expect::Fail => "fail",
                Expect::Pass => "pass",
            }
            .to_string()
        });
    }
    finish_merged(report, plan.gate.family);
    // A shard's verdicts are provisional — an additive check's shard is judged on its share
    // alone, and its counts are what `merge` judges — so a shard exits 0 unless it could not
    // do its job (2), and `merge` gives the run's status.
    if plan.shard.is_some() && report.summary.exit_code == 1 {
        report.summary.exit_code = 0;
    }
    if let Some(p) = &plan.scene {
        report.plan = serde_json::to_value(p).ok();
        if !p.adequate() && report.summary.exit_code == 0 {
            report.summary.exit_code = 1;
        }
    }
}

/// Rules 2 and 3 on a report whose expectations are already marked: replications settled,
/// the family-wise gate, the summary and exit status. [`finish`] applies them to a run, and
/// `merge` to the run its shards make up (bands and suspect rule are the report's own).
pub fn finish_merged(report: &mut Report, family: Option<FamilyWise>) {
    settle_replications(report);
    if let Some(f) = family {
        family_gate(report, f);
    }
    report.partial = false;
    summarize(report);
}

/// The gate's bands and suspect rule, recorded in a new report (partial reports are
/// summarized with them while the run goes on).
pub fn record_gate(report: &mut Report, gate: &Gate) {
    report.bands = gate.bands;
    report.fail_on_suspect = gate.fail_on_suspect;
}

/// Adjust every p-value of the run for the family and judge each p-valued check on it.
pub fn family_gate(report: &mut Report, f: FamilyWise) {
    {
        let ps: Vec<_> = report.checks().filter_map(|c| c.outcome.p_value).collect();
        let mut adjusted = f.correction.adjust(&ps).into_iter();
        for c in report.generators.iter_mut().flat_map(|g| &mut g.checks) {
            if c.outcome.p_value.is_some() {
                let adj = adjusted.next().expect("one adjusted p per p-value");
                let fail = adj.ln_min_tail() < (f.alpha / 2.0).ln();
                if matches!(
                    c.outcome.verdict,
                    Verdict::Pass | Verdict::Suspect | Verdict::Fail
                ) {
                    c.outcome.verdict = if fail { Verdict::Fail } else { Verdict::Pass };
                }
                c.adjusted_p = Some(adj);
            }
        }
        report.family = Some(FamilyGate {
            correction: f.correction,
            alpha: f.alpha,
            family_size: ps.len(),
        });
    }
}

/// A suspect check with fresh-seed replications (`--replicate K`) is settled by them, as
/// TestU01 advises: it fails if any replication is outside the pass band again, and passes
/// (with a note) if all of them pass. A check already settled is left as it is.
pub fn settle_replications(report: &mut Report) {
    for c in report.generators.iter_mut().flat_map(|g| &mut g.checks) {
        if c.outcome.verdict != Verdict::Suspect || c.replications.is_empty() {
            continue;
        }
        let again = c
            .replications
            .iter()
            .filter(|r| !matches!(r.verdict, Verdict::Pass))
            .count();
        let n = c.replications.len();
        if again > 0 {
            c.outcome.verdict = Verdict::Fail;
            c.outcome.notes.push(format!(
                "suspect, and {again} of {n} fresh-seed replications were not a pass"
            ));
        } else {
            c.outcome.verdict = Verdict::Pass;
            c.outcome.notes.push(format!(
                "suspect at first; all {n} fresh-seed replications passed"
            ));
        }
    }
}

/// Settle replicated suspects, then recount the summary and the exit status (also of
/// partial reports). When every generator carries an expectation (the profile's default set,
/// run as a self-test), the status is 1 when one did not do as expected, else 2 when a check
/// errored or could not run, else 0: a failure outranks an error, as outside a self-test.
pub fn summarize(report: &mut Report) {
    settle_replications(report);
    for g in &mut report.generators {
        if let Some(e) = &g.expected {
            let failed = g.checks.iter().any(|c| c.outcome.verdict == Verdict::Fail);
            g.as_expected = Some(failed == (e == "fail"));
        }
    }
    let mut s = Summary::default();
    for c in report.checks() {
        s.checks += 1;
        match c.outcome.verdict {
            Verdict::Pass => s.pass += 1,
            Verdict::Suspect => s.suspect += 1,
            Verdict::Fail => s.fail += 1,
            Verdict::Skipped { .. } => s.skipped += 1,
            Verdict::NotRun { .. } => s.not_run += 1,
            Verdict::Info => s.info += 1,
            Verdict::Error { .. } => s.error += 1,
        }
    }
    let self_test =
        !report.generators.is_empty() && report.generators.iter().all(|g| g.as_expected.is_some());
    // A failure outranks an error in both modes (the run found a defect; the report has
    // both): in a self-test the failure is a generator that did not do as expected.
    s.exit_code = if self_test {
        if report
            .generators
            .iter()
            .any(|g| g.as_expected == Some(false))
        {
            1
        } else if s.error > 0 || s.not_run > 0 {
            2
        } else {
            0
        }
    } else if s.fail > 0 || (report.fail_on_suspect && s.suspect > 0) {
        1
    } else if s.error > 0 || s.not_run > 0 {
        2
    } else {
        0
    };
    report.summary = s;
}

/// `sampler`: 1 when a test failed, 2 when one could not run, else 0 (a suspect passes).
pub fn sampler_exit(v: &Verdict) -> u8 {
    match v {
        Verdict::Fail => 1,
        Verdict::NotRun { .. } | Verdict::Error { .. } => 2,
        _ => 0,
    }
}

/// `compare`: 1 when a check that passed in the old report fails in the new one (a
/// regression), else 0; other changes of verdict are reported, not gated.
pub fn compare_exit(c: &crate::report::compare::Comparison) -> u8 {
    u8::from(c.counts.regressions > 0)
}

/// `lattice`: 1 when any LCG's spectral test failed, else 0.
pub fn lattice_exit(verdicts: &[Verdict]) -> u8 {
    u8::from(verdicts.contains(&Verdict::Fail))
}

/// `plan`: 1 when the scene's requirements cannot all be met, else 0.
pub fn plan_exit(plan: &Plan) -> u8 {
    u8::from(!plan.adequate())
}

/// `bench`'s gate: a configuration fails when its bias at the largest sample count is more
/// than this many standard errors from 0.
///
/// With S seeds per point, bias/se of an unbiased estimator follows Student's t with S − 1
/// degrees of freedom (for estimates close to normal, as means of n ≥ 16 paths are), so a
/// good generator fails a configuration with probability P(|t| > 5): 2.1e-5 at the default
/// S = 32, 1.6e-4 at S = 16, 1.6e-3 at S = 8 (numerical integration of the t density).
/// RANDU on `lattice-trap` converges to 2 instead of 1 (hundreds of standard errors).
pub const BENCH_BIAS_Z_LIMIT: f64 = 5.0;

/// `bench`: judge every configuration by the bias gate ([`BENCH_BIAS_Z_LIMIT`]), record the
/// verdicts and the rule in the report, and return 1 when one failed, else 0. A
/// zero-variance configuration (its standard error is rounding noise) fails when its bias
/// exceeds rounding, 1e-9 relative to the exact value. A NaN bias fails.
pub fn bench_exit(report: &mut BenchReport) -> u8 {
    report.gate = Some(format!(
        "fail when |bias| > {BENCH_BIAS_Z_LIMIT} standard errors at the largest n (false alarm \
         for an unbiased estimator: P(|t_(S-1)| > {BENCH_BIAS_Z_LIMIT}), 2.1e-5 at S = 32); \
         zero variance: when |bias| > 1e-9 relative"
    ));
    let mut code = 0;
    for c in &mut report.configs {
        // Zero variance (within rounding): the standard error is rounding noise, so z is
        // meaningless there and the bias itself is judged.
        let biased = match c.bias_z {
            Some(z) if !c.zero_variance => z.is_nan() || z.abs() > BENCH_BIAS_Z_LIMIT,
            _ => c.bias.is_nan() || c.bias.abs() > 1e-9 * c.exact.abs().max(1.0),
        };
        c.verdict = Some(if biased {
            code = 1;
            Verdict::Fail
        } else {
            Verdict::Pass
        });
    }
    code
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::outcome::Outcome;
    use crate::report::{CheckReport, Correction, GeneratorReport};
    use crate::stats::{Bands, PValue};

    fn check(verdict: Verdict, p: Option<f64>) -> CheckReport {
        let mut outcome = Outcome::new(verdict);
        outcome.p_value = p.map(PValue::from_p);
        CheckReport {
            id: "x".into(),
            params: Default::default(),
            seed: None,
            seed_kind: "run".into(),
            outcome,
            seconds: 0.0,
            replications: Vec::new(),
            adjusted_p: None,
            shard: None,
        }
    }

    fn generator(checks: Vec<CheckReport>, expected: Option<&str>) -> GeneratorReport {
        GeneratorReport {
            spec: "g".into(),
            seed: None,
            bits: 32,
            range: [0, u32::MAX as u64],
            uniform_map: String::new(),
            checks,
            expected: expected.map(String::from),
            as_expected: None,
            progression: None,
        }
    }

    fn report(gens: Vec<GeneratorReport>) -> Report {
        let mut r = Report::new(None, None);
        r.generators = gens;
        r
    }

    fn exit(mut r: Report) -> u8 {
        summarize(&mut r);
        r.summary.exit_code
    }

    #[test]
    fn exit_status() {
        let pass = || check(Verdict::Pass, Some(0.5));
        let fail = || check(Verdict::Fail, Some(1e-12));
        let suspect = || check(Verdict::Suspect, Some(1e-4));
        let not_run = || {
            check(
                Verdict::NotRun {
                    reason: "short".into(),
                },
                None,
            )
        };
        assert_eq!(exit(report(vec![generator(vec![pass()], None)])), 0);
        assert_eq!(exit(report(vec![generator(vec![pass(), fail()], None)])), 1);
        assert_eq!(exit(report(vec![generator(vec![suspect()], None)])), 0);
        let mut r = report(vec![generator(vec![suspect()], None)]);
        r.fail_on_suspect = true;
        assert_eq!(exit(r), 1);
        assert_eq!(
            exit(report(vec![generator(vec![pass(), not_run()], None)])),
            2
        );
        // A failure outranks missing data: the run found a defect.
        assert_eq!(
            exit(report(vec![generator(vec![fail(), not_run()], None)])),
            1
        );
    }

    #[test]
    fn self_test_expectations() {
        let good = || generator(vec![check(Verdict::Pass, Some(0.5))], Some("pass"));
        let bad = || generator(vec![check(Verdict::Fail, Some(1e-20))], Some("fail"));
        assert_eq!(exit(report(vec![good(), bad()])), 0);
        // A known-bad generator that passes is the harness's failure …
        let missed = generator(vec![check(Verdict::Pass, Some(0.5))], Some("fail"));
        assert_eq!(exit(report(vec![good(), missed])), 1);
        // … and so is a good one that fails.
        let false_alarm = generator(vec![check(Verdict::Fail, Some(1e-20))], Some("pass"));
        assert_eq!(exit(report(vec![false_alarm, bad()])), 1);
        // An error with every generator as expected: the harness could not do its job …
        let error = || {
            check(
                Verdict::Error {
                    message: "read error".into(),
                },
                None,
            )
        };
        let errored = generator(vec![check(Verdict::Pass, Some(0.5)), error()], Some("pass"));
        assert_eq!(exit(report(vec![errored, bad()])), 2);
        // … but a failure outranks it, in a self-test as outside one (before: 2 won here).
        let missed = generator(vec![check(Verdict::Pass, Some(0.5))], Some("fail"));
        let errored = generator(vec![check(Verdict::Pass, Some(0.5)), error()], Some("pass"));
        assert_eq!(exit(report(vec![errored, missed])), 1);
        let false_alarm = generator(
            vec![check(Verdict::Fail, Some(1e-20)), error()],
            Some("pass"),
        );
        assert_eq!(exit(report(vec![false_alarm, bad()])), 1);
    }

    #[test]
    fn family_gate_holm_and_sidak() {
        // Three p-values; Holm multiplies the smallest by 3, the next by 2 (monotone), so
        // with alpha = 0.01 (smaller tail against 0.005) only the first fails.
        let ps = [1e-4, 0.2, 0.6];
        for correction in [Correction::Holm, Correction::Sidak] {
            let checks = ps.iter().map(|&p| check(Verdict::Pass, Some(p))).collect();
            let mut r = report(vec![generator(checks, None)]);
            family_gate(
                &mut r,
                FamilyWise {
                    correction,
                    alpha: 0.01,
                },
            );
            let verdicts: Vec<_> = r.checks().map(|c| c.outcome.verdict.clone()).collect();
            assert_eq!(verdicts, [Verdict::Fail, Verdict::Pass, Verdict::Pass]);
            let adj = r.checks().next().unwrap().adjusted_p.unwrap().p();
            let want = match correction {
                Correction::Holm => 3e-4,
                Correction::Sidak => 1.0 - (1.0 - 1e-4f64).powi(3),
            };
            assert!(
                (adj - want).abs() < 1e-12 * want,
                "{correction:?}: {adj} vs {want}"
            );
            assert_eq!(r.family.as_ref().unwrap().family_size, 3);
        }
        // The gate judges on the adjusted p alone: a check the bands called suspect at
        // p = 0.2 (say, with --suspect-below 0.3) passes at alpha = 0.01.
        let mut r = report(vec![generator(
            vec![check(Verdict::Suspect, Some(0.2))],
            None,
        )]);
        family_gate(
            &mut r,
            FamilyWise {
                correction: Correction::Holm,
                alpha: 0.01,
            },
        );
        assert_eq!(r.checks().next().unwrap().outcome.verdict, Verdict::Pass);
    }

    #[test]
    fn replications_settle_a_suspect() {
        let replicated = |verdicts: &[Verdict]| {
            let mut c = check(Verdict::Suspect, Some(2e-4));
            c.replications = verdicts
                .iter()
                .map(|v| crate::report::Replication {
                    seed: 1,
                    p_value: Some(PValue::from_p(0.5)),
                    verdict: v.clone(),
                })
                .collect();
            let mut r = report(vec![generator(vec![c], None)]);
            summarize(&mut r);
            let c = r.checks().next().unwrap().clone();
            (c.outcome.verdict, r.summary.exit_code)
        };
        // Recovers: every replication passes.
        assert_eq!(
            replicated(&[Verdict::Pass, Verdict::Pass]),
            (Verdict::Pass, 0)
        );
        // Does not recover: one replication is suspect again.
        assert_eq!(
            replicated(&[Verdict::Pass, Verdict::Suspect]),
            (Verdict::Fail, 1)
        );
        // No replications: a suspect stays suspect (and passes the run without --fail-on).
        assert_eq!(replicated(&[]), (Verdict::Suspect, 0));
    }

    #[test]
    fn other_commands() {
        assert_eq!(sampler_exit(&Verdict::Suspect), 0);
        assert_eq!(sampler_exit(&Verdict::Fail), 1);
        assert_eq!(
            sampler_exit(&Verdict::NotRun {
                reason: String::new()
            }),
            2
        );
        assert_eq!(lattice_exit(&[Verdict::Pass, Verdict::Fail]), 1);
        assert_eq!(lattice_exit(&[Verdict::Pass]), 0);
        let _ = Bands::default();
    }
}
