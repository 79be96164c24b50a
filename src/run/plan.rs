//! [`RunPlan`]: one validated value that says everything a run will do — the sources with
//! their seeds and expectations, the checks with their sizes, the verdict bands, the
//! family-wise gate, replication and parallelism — built from a [`Profile`] or a scene
//! [`Plan`] plus the command line's [`Overrides`]. Every validation of a run happens here, so
//! a run that starts has nothing left to refuse, and an error names the field and the fix.

use crate::check::{self, Battery, Check, CheckParams};
use crate::generator::{Seed, SeedSpace};
use crate::profile::{DEFAULT_SEED, Profile};
use crate::report::{Correction, ShardMark};
use crate::scene::Plan;
use crate::spec::GeneratorSpec;
use crate::spec::parse_number;
use crate::stats::Bands;
use crate::{Error, Result};

/// What the command line adds to, or overrides in, a profile or scene.
#[derive(Debug, Clone)]
pub struct Overrides {
    /// Generator specs; empty: the profile's default set, run as a self-test.
    pub specs: Vec<String>,
    /// Check specs (`id:key=value,…`); empty: the profile's checks.
    pub checks: Vec<String>,
    /// `--seed`: a number (`2^k±d`, `0x…`) or `random`.
    pub seed: Option<String>,
    /// SUSPECT below this tail (validated: `0 < fail ≤ suspect < 0.5`).
    pub suspect_below: f64,
    /// FAIL below this tail.
    pub fail_below: f64,
    /// Suspect checks fail the run.
    pub fail_on_suspect: bool,
    /// Fresh-seed replications of a suspect check.
    pub replicate: u32,
    /// Family-wise level `--alpha` (in (0, 1)) and its correction.
    pub alpha: Option<f64>,
    /// The correction used with `alpha`.
    pub correction: Correction,
    /// Worker threads (`None`: all cores; 0 is refused).
    pub jobs: Option<usize>,
    /// `--shard INDEX/COUNT`: this process's share of a sharded run.
    pub shard: Option<String>,
}

impl Default for Overrides {
    fn default() -> Self {
        let bands = Bands::default();
        Overrides {
            specs: Vec::new(),
            checks: Vec::new(),
            seed: None,
            suspect_below: bands.suspect,
            fail_below: bands.fail,
            fail_on_suspect: false,
            replicate: 0,
            alpha: None,
            correction: Correction::Holm,
            jobs: None,
            shard: None,
        }
    }
}

/// A self-test expectation of the profile's default set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Expect {
    /// Known good: must pass every check.
    Pass,
    /// Known bad: must fail at least one check.
    Fail,
}

/// One source of the run.
#[derive(Debug, Clone)]
pub struct PlannedSource {
    /// The parsed spec.
    pub spec: GeneratorSpec,
    /// The seed it is built with (ignored by streams).
    pub seed: u64,
    /// For the profile's default set: what it must do.
    pub expect: Option<Expect>,
}

/// Family-wise gating across every p-value of the run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FamilyWise {
    /// Holm or Šidák.
    pub correction: Correction,
    /// The family-wise level, in (0, 1).
    pub alpha: f64,
}

/// How outcomes become verdicts and the exit status (applied by [`super::policy`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gate {
    /// The p-value bands.
    pub bands: Bands,
    /// Suspect checks fail the run.
    pub fail_on_suspect: bool,
    /// Fresh-seed replications of a suspect check (0: none).
    pub replicate: u32,
    /// Family-wise gating, if asked for.
    pub family: Option<FamilyWise>,
}

/// The profile name a progressive run's report carries.
pub const PROGRESSIVE: &str = "progressive";

/// A validated run.
pub struct RunPlan {
    /// The profile's name (`scene-NAME` for a scene).
    pub profile: String,
    /// The run seed: the command line's, else the profile's, else [`DEFAULT_SEED`].
    pub run_seed: u64,
    /// The sources, in order.
    pub sources: Vec<PlannedSource>,
    /// The checks, in plan order, run on every source.
    pub battery: Battery,
    /// Verdict policy.
    pub gate: Gate,
    /// For `run --scene`: the scene's plan (its adequacy gates the run).
    pub scene: Option<Plan>,
    /// Worker threads (`None`: all cores).
    pub jobs: Option<usize>,
    /// This run's share of a sharded run (`--shard i/N`), if it is one.
    pub shard: Option<ShardMark>,
}

impl RunPlan {
    /// The plan of `profile` with the command line's overrides.
    pub fn from_profile(profile: Profile, o: &Overrides) -> Result<Self> {
        let checks = if o.checks.is_empty() {
            profile.build_checks()?
        } else {
            o.checks
                .iter()
                .map(|c| {
                    let (id, params) = CheckParams::parse(c)?;
                    check::build(&id, &params)
                })
                .collect::<Result<Vec<_>>>()?
        };
        RunPlan::assemble(profile, checks, None, o)
    }

    /// The plan of a progressive run (`run SPEC --until SIZE`): the named sources, seeds and
    /// gate of a run, and no fixed-size checks (the streaming battery is
    /// [`crate::check::stream::battery`]). A source must be named.
    pub fn progressive(o: &Overrides) -> Result<Self> {
        if o.specs.is_empty() {
            return Err(Error::invalid(
                "run --until",
                "name the source to read progressively, e.g. `run xorshift128+ --until 1GB`",
            ));
        }
        let profile = Profile {
            name: PROGRESSIVE.to_string(),
            description: "the streaming battery at doubling lengths".to_string(),
            seed: None,
            generators: Vec::new(),
            expect: Default::default(),
            include: Vec::new(),
            checks: Vec::new(),
        };
        RunPlan::assemble(profile, Vec::new(), None, o)
    }

    /// The plan a path-tracing scene needs, on the scene's generator unless specs are given.
    pub fn from_scene(plan: Plan, o: &Overrides) -> Result<Self> {
        let profile = Profile {
            name: format!("scene-{}", plan.scene.name),
            description: format!("the checks scene `{}` needs", plan.scene.name),
            seed: None,
            generators: vec![plan.scene.generator.clone()],
            expect: Default::default(),
            include: Vec::new(),
            checks: Vec::new(),
        };
        let checks = plan.build_checks()?;
        RunPlan::assemble(profile, checks, Some(plan), o)
    }

    fn assemble(
        profile: Profile,
        checks: Vec<Box<dyn Check>>,
        scene: Option<Plan>,
        o: &Overrides,
    ) -> Result<Self> {
        let default_set = o.specs.is_empty();
        let names: &[String] = if default_set {
            &profile.generators
        } else {
            &o.specs
        };
        // The default set runs as a self-test when the profile says what each should do.
        let expectations: Vec<Option<Expect>> = names
            .iter()
            .map(|n| {
                Ok(if default_set {
                    profile
                        .expects_failure(n)?
                        .map(|fail| if fail { Expect::Fail } else { Expect::Pass })
                } else {
                    None
                })
            })
            .collect::<Result<_>>()?;
        if names.is_empty() {
            return Err(Error::invalid(
                "run",
                format!(
                    "no generator named, and profile `{}` lists none",
                    profile.name
                ),
            ));
        }
        let specs = names
            .iter()
            .map(|n| GeneratorSpec::parse(n))
            .collect::<Result<Vec<_>>>()?;
        if specs.iter().filter(|s| s.reads_stdin()).count() > 1 {
            return Err(Error::invalid(
                "run",
                "stdin can be read only once: name it once",
            ));
        }
        let drawn = o.seed.as_deref().map(parse_seed).transpose()?;
        // `--seed random`: one seed every source without a seed of its own accepts exactly,
        // so the report's run seed and every generator's seed are that one number, and
        // `--seed N` (or `seed=N` in each spec) reruns the run exactly.
        let random = o.seed.as_deref() == Some(RANDOM);
        let cli_seed = match drawn {
            Some(h) if random => {
                let spaces: Vec<SeedSpace> = specs
                    .iter()
                    .filter(|s| s.spec_seed().is_none())
                    .filter_map(seed_space)
                    .collect();
                Some(SeedSpace::common(&spaces, h))
            }
            other => other,
        };
        let default_seed = profile.seed.unwrap_or(DEFAULT_SEED);
        let sources = specs
            .into_iter()
            .zip(expectations)
            .map(|(spec, expect)| {
                // A spec's own seed is kept under `--seed random` (it is no conflict).
                let cli = cli_seed.filter(|_| !(random && spec.spec_seed().is_some()));
                let seed = seed_for(&spec, cli, default_seed)?;
                if spec.is_seedable() {
                    // A seed the generator refuses (≥ m, 0 for a multiplicative LCG, beyond 32
                    // bits) is refused here, in its own words; building a seeded built-in is
                    // cheap and reads nothing. Streams are opened by the session.
                    spec.build(Seed::Exact(seed))?;
                }
                Ok(PlannedSource { spec, seed, expect })
            })
            .collect::<Result<Vec<_>>>()?;
        let family = match o.alpha {
            Some(a) if !(a > 0.0 && a < 1.0) => {
                return Err(Error::invalid(
                    "--alpha",
                    format!("must be in (0, 1), got {a}"),
                ));
            }
            Some(alpha) => Some(FamilyWise {
                correction: o.correction,
                alpha,
            }),
            None => None,
        };
        // One rule for bands (`Bands::new`); the error names the flags that set them.
        let bands = Bands::new(o.suspect_below, o.fail_below).map_err(|_| {
            Error::invalid(
                "--fail-below/--suspect-below",
                format!(
                    "need 0 < fail ≤ suspect < 0.5, got fail {} and suspect {}",
                    o.fail_below, o.suspect_below
                ),
            )
        })?;
        check_jobs(o.jobs, "run")?;
        let shard = o.shard.as_deref().map(parse_shard).transpose()?;
        if shard.is_some() {
            if scene.is_some() {
                return Err(Error::invalid(
                    "--shard",
                    "shards a profile's run, not a scene's (run the scene's checks with \
                     --profile and --check instead)",
                ));
            }
            if o.replicate > 0 {
                return Err(Error::invalid(
                    "--shard",
                    "cannot be combined with --replicate: an additive check is suspect or not \
                     only once its shards are merged (replicate a suspect check of the merged \
                     report with a run of that check and another --seed)",
                ));
            }
            if let Some(s) = sources
                .iter()
                .find(|s| s.spec.reads_stdin() || s.spec.is_command())
            {
                return Err(Error::invalid(
                    "--shard",
                    format!(
                        "source `{}` is a pipe: a pipe has no byte ranges to split (write the \
                         words to a binary file and name it with file:)",
                        s.spec.canonical()
                    ),
                ));
            }
            if let Some(s) = sources
                .iter()
                .find(|s| !s.spec.is_seedable() && !s.spec.is_file())
            {
                return Err(Error::invalid(
                    "--shard",
                    format!(
                        "source `{}` has neither a seed nor a file: nothing to split",
                        s.spec.canonical()
                    ),
                ));
            }
        }
        Ok(RunPlan {
            profile: profile.name,
            run_seed: cli_seed.unwrap_or(default_seed),
            sources,
            battery: Battery { checks },
            gate: Gate {
                bands,
                fail_on_suspect: o.fail_on_suspect,
                replicate: o.replicate,
                family,
            },
            scene,
            jobs: o.jobs,
            shard,
        })
    }

    /// The report's default file stem: the profile, then every source (`smoke-minstd-randu`).
    pub fn stem_parts(&self) -> Vec<String> {
        std::iter::once(self.profile.clone())
            .chain(self.sources.iter().map(|s| s.spec.canonical()))
            .collect()
    }
}

/// The most worker threads `--jobs` may ask for: 4 × the cores the process may use, and at
/// least 64. Beyond that, threads only add start-up and scheduling cost (5000 threads took
/// 65 s for a check that takes a millisecond), so a larger number is taken for a typo.
pub fn max_jobs() -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    (4 * cores).max(64)
}

/// `--jobs` of `command` (`run`, `bench`): `None` (all cores) or 1 ..= [`max_jobs`].
pub fn check_jobs(jobs: Option<usize>, command: &str) -> Result<Option<usize>> {
    match jobs {
        Some(0) => Err(Error::invalid(
            format!("{command} --jobs"),
            "must be at least 1, got 0",
        )),
        Some(j) if j > max_jobs() => Err(Error::invalid(
            format!("{command} --jobs"),
            format!(
                "must be at most {} (4 × the {} cores, and at least 64), got {j}",
                max_jobs(),
                std::thread::available_parallelism().map_or(1, |n| n.get())
            ),
        )),
        j => Ok(j),
    }
}

/// The most shards a run may be split into.
pub const MAX_SHARDS: u32 = 1 << 16;

/// `--shard INDEX/COUNT`: 0 ≤ INDEX < COUNT ≤ [`MAX_SHARDS`] (indices from 0, as Slurm's
/// array task ids and Kubernetes' completion indices are).
pub fn parse_shard(text: &str) -> Result<ShardMark> {
    let bad = |why: String| Error::invalid("--shard", format!("`{text}`: {why}"));
    let (i, n) = text
        .split_once('/')
        .ok_or_else(|| bad("expected INDEX/COUNT, e.g. 0/4".into()))?;
    let num = |t: &str, what: &str| {
        t.trim()
            .parse::<u32>()
            .map_err(|_| bad(format!("{what} `{t}` is not a whole number")))
    };
    let (index, count) = (num(i, "INDEX")?, num(n, "COUNT")?);
    if count == 0 || count > MAX_SHARDS {
        return Err(bad(format!("COUNT must be in 1..={MAX_SHARDS}")));
    }
    if index >= count {
        return Err(bad(format!(
            "INDEX counts from 0, so it must be below COUNT = {count}"
        )));
    }
    Ok(ShardMark {
        index: Some(index),
        count,
    })
}

/// The `--seed` value that draws a seed.
pub const RANDOM: &str = "random";

/// `--seed`: a number (`12345`, `2^32-1`, `0x…`) or `random` (64 bits drawn from the OS's
/// hasher keys and the process id; the plan maps them into the seeds every source accepts
/// and records the result as the run seed).
pub fn parse_seed(text: &str) -> Result<u64> {
    if text == RANDOM {
        use std::hash::{BuildHasher, Hasher};
        let mut h = std::collections::hash_map::RandomState::new().build_hasher();
        h.write_u64(std::process::id() as u64);
        return Ok(h.finish());
    }
    let v = parse_number(text, "--seed")?;
    u64::try_from(v).map_err(|_| Error::invalid("--seed", format!("`{text}` is beyond 2^64 - 1")))
}

/// The seed for `spec`: its own, the command line's, or the default — a default that is not
/// a valid seed for this generator (e.g. 12345 ≥ m) is mapped into its valid seeds.
pub fn seed_for(spec: &GeneratorSpec, cli: Option<u64>, default: u64) -> Result<u64> {
    let s = spec.resolve_seed(cli, default)?;
    if let Some(p) = spec.driver().lcg_params()
        && spec.spec_seed().is_none()
        && cli.is_none()
        && p.check_seed(s, "default").is_err()
    {
        return Ok(p.reduce_seed(s));
    }
    Ok(s)
}

/// The exact seeds `spec` accepts (`None` for a finite stream, which takes no seed): a
/// built-in's, or the generator's that drives a `pit:` source.
fn seed_space(spec: &GeneratorSpec) -> Option<SeedSpace> {
    match spec {
        GeneratorSpec::BuiltIn(b) => Some(b.seed_space()),
        GeneratorSpec::Pit { inner, .. } | GeneratorSpec::View { inner, .. } => seed_space(inner),
        GeneratorSpec::Stream { .. } => None,
        GeneratorSpec::Hash { .. } => Some(SeedSpace::bits(32)),
        GeneratorSpec::Family { .. } => Some(SeedSpace::bits(64)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn smoke() -> Profile {
        Profile::built_in("smoke").unwrap()
    }

    fn err(o: Overrides) -> String {
        match RunPlan::from_profile(smoke(), &o) {
            Ok(_) => panic!("plan accepted"),
            Err(e) => e.to_string(),
        }
    }

    fn named(specs: &[&str]) -> Overrides {
        Overrides {
            specs: specs.iter().map(|s| s.to_string()).collect(),
            checks: vec!["period".into()],
            ..Overrides::default()
        }
    }

    #[test]
    fn the_default_set_is_a_self_test() {
        let plan = RunPlan::from_profile(smoke(), &Overrides::default()).unwrap();
        let expect: Vec<_> = plan
            .sources
            .iter()
            .map(|s| (s.spec.canonical(), s.expect))
            .collect();
        assert!(expect.contains(&("randu".into(), Some(Expect::Fail))));
        assert!(expect.contains(&("mt19937".into(), Some(Expect::Pass))));
        assert_eq!(plan.run_seed, DEFAULT_SEED);
        assert!(!plan.battery.checks.is_empty());
        // Named generators are gated as usual: no expectations.
        let plan = RunPlan::from_profile(smoke(), &named(&["randu"])).unwrap();
        assert_eq!(plan.sources[0].expect, None);
        assert_eq!(plan.battery.checks.len(), 1);
        assert_eq!(plan.stem_parts(), vec!["smoke", "randu"]);
    }

    #[test]
    fn errors_name_the_field() {
        let e = err(Overrides {
            alpha: Some(1.5),
            ..named(&["minstd"])
        });
        assert!(e.contains("--alpha") && e.contains("(0, 1)"), "{e}");
        let e = err(Overrides {
            fail_below: 0.01,
            suspect_below: 0.001,
            ..named(&["minstd"])
        });
        assert!(e.contains("--fail-below/--suspect-below"), "{e}");
        let e = err(named(&["stdin", "stdin:u64le"]));
        assert!(e.contains("stdin can be read only once"), "{e}");
        let e = err(Overrides {
            jobs: Some(0),
            ..named(&["minstd"])
        });
        assert!(e.contains("--jobs"), "{e}");
        let e = err(Overrides {
            jobs: Some(max_jobs() + 1),
            ..named(&["minstd"])
        });
        assert!(
            e.contains("--jobs") && e.contains(&format!("at most {}", max_jobs())),
            "{e}"
        );
        assert!(max_jobs() >= 64);
        assert!(
            RunPlan::from_profile(
                smoke(),
                &Overrides {
                    jobs: Some(max_jobs()),
                    ..named(&["minstd"])
                }
            )
            .is_ok()
        );
        let e = err(Overrides {
            seed: Some("2^64".into()),
            ..named(&["pcg32"])
        });
        assert!(e.contains("--seed"), "{e}");
        let e = err(Overrides {
            checks: vec!["no-such-check".into()],
            ..named(&["minstd"])
        });
        assert!(e.contains("no-such-check"), "{e}");
    }

    #[test]
    fn a_default_seed_outside_an_lcg_is_reduced_but_a_given_one_is_not() {
        // 12345 ≥ m = 1000: the default is mapped into the valid seeds …
        let plan = RunPlan::from_profile(smoke(), &named(&["lcg:m=1000,a=21,c=1"])).unwrap();
        assert!(plan.sources[0].seed < 1000);
        // … a seed the user gave is checked, not changed.
        let e = err(Overrides {
            seed: Some("12345".into()),
            ..named(&["lcg:m=1000,a=21,c=1"])
        });
        assert!(e.contains("seed: must be below the modulus 1000"), "{e}");
        let e = err(Overrides {
            seed: Some("2^40".into()),
            ..named(&["mt19937"])
        });
        assert!(e.contains("mt19937: seed: must fit in 32 bits"), "{e}");
    }

    #[test]
    fn seeds_parse() {
        assert_eq!(parse_seed("2^32+1").unwrap(), (1u64 << 32) + 1);
        assert_eq!(parse_seed("0x10").unwrap(), 16);
        assert!(parse_seed("-1").is_err());
        // `random` draws a fresh seed each time (two equal draws: probability 2^-64).
        assert_ne!(parse_seed("random").unwrap(), parse_seed("random").unwrap());
    }
}
