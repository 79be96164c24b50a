//! The old home of the spec grammar, kept so that `crate::generator::spec::…` paths still
//! work: the grammar now lives in [`crate::spec`], above both the generators and the
//! samplers (`pit:` needs the sampler registry).

pub use crate::generator::builtin::DocumentedPeriod;
pub use crate::generator::seed::Seed;
pub use crate::spec::{BUILT_INS, GeneratorSpec, Listed as BuiltIn, parse_number};
