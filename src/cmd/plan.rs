//! `plan`: what a path-tracing scene needs, as text (and JSON).

use super::output;
use crate::cmd::args::PlanArgs;
use rngharness::report::Envelope;
use rngharness::run::policy;
use rngharness::scene::{Plan, Scene};
use rngharness::{Error, Result};

/// A scene profile by name or path; an estimator's name (for `bench --scene`) is refused
/// with a word on the difference.
pub fn load_scene(name: &str) -> Result<Scene> {
    Scene::load(name).map_err(|e| {
        if rngharness::bench::estimators::ESTIMATORS.contains(&name)
            && !std::path::Path::new(name).exists()
        {
            let profiles: Vec<&str> = rngharness::scene::BUILT_IN
                .iter()
                .map(|(n, _)| *n)
                .collect();
            Error::invalid(
                format!("scene `{name}`"),
                format!(
                    "that is an estimator scene (for `bench --scene`); scene profiles are {} \
                     or a TOML file",
                    profiles.join(", ")
                ),
            )
        } else {
            e
        }
    })
}

/// `rngharness plan --scene NAME`: the text on stdout, or on stderr when the JSON goes to
/// stdout; the exit status says whether the scene's requirements can be met.
pub fn command(args: &PlanArgs) -> Result<u8> {
    let scene = load_scene(&args.scene)?;
    let plan = Plan::from_scene(&scene)?;
    let text = plan.to_text();
    let json = || Envelope::new("plan").wrap(&plan).to_json();
    match args.json.as_deref() {
        Some("-") => {
            eprint!("{text}");
            output::stdout(&json())?;
        }
        Some(path) => {
            output::file(std::path::Path::new(path), json().as_bytes())?;
            output::stdout(&text)?;
        }
        None => output::stdout(&text)?,
    }
    Ok(policy::plan_exit(&plan))
}
