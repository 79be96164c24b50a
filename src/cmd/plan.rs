//! `plan`: what a path-tracing scene needs, as text (and JSON).

use super::output;
use crate::cmd::args::PlanArgs;
use rngharness::Result;
use rngharness::report::Envelope;
use rngharness::run::policy;
use rngharness::scene::{Plan, Scene};

/// `rngharness plan --scene NAME`: the text on stdout, or on stderr when the JSON goes to
/// stdout; the exit status says whether the scene's requirements can be met.
pub fn command(args: &PlanArgs) -> Result<u8> {
    let scene = Scene::load(&args.scene)?;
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
