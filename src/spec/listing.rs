//! Every name the grammar accepts, with its line for `rngharness list` ([`BUILT_INS`]): the
//! built-in generators, taken from their rows, then the forms that are grammar rather than
//! rows (streams of words and a sampler's PIT values). Name suggestions for a mistyped
//! generator come from the same list.

use crate::generator::registry::GENERATORS;

/// A name the grammar accepts and its one line for listings.
#[derive(Debug, Clone, Copy)]
pub struct Listed {
    /// The name used in specs.
    pub name: &'static str,
    /// One line for `rngharness list`.
    pub description: &'static str,
}

/// The forms that are grammar, not rows: they take a path, a command or a sampler rather
/// than `key=value` parameters.
pub const FORMS: &[Listed] = &[
    Listed {
        name: "file",
        description: "words from a file: file:PATH[,FORMAT] (default u32le)",
    },
    Listed {
        name: "stdin",
        description: "words from standard input: stdin[:FORMAT] (default u32le)",
    },
    Listed {
        name: "cmd",
        description: "words from a shell command's stdout: cmd:COMMAND[,FORMAT]",
    },
    Listed {
        name: "pit",
        description: "a sampler's PIT values as 53-bit words: pit:SAMPLER[@GENERATOR] (default \
                      mt19937), so the whole battery tests a warp",
    },
    Listed {
        name: "hash",
        description: "a renderer's hash (see the hashes): hash:NAME[@counter|@raster=WxH][,frames=F]\
                      [,seed=S]; the seed is the first counter value or frame",
    },
    Listed {
        name: "family",
        description: "many streams of a built-in read side by side: family:SPEC@SEEDING[,streams=N]\
                      [,depth=D][,order=across|serial][,seed=S]; SEEDING seq[=B] (seed B + k), \
                      hash=NAME, stream (PCG32 ids), jump (substreams); default 4096 × 16, across",
    },
];

/// Every name the grammar accepts, with a one-line description: the rows of
/// [`GENERATORS`] in their order, then [`FORMS`].
pub const BUILT_INS: &[Listed] = &listing::<{ GENERATORS.len() + FORMS.len() }>();

/// [`BUILT_INS`], built at compile time so that it stays a plain slice.
const fn listing<const N: usize>() -> [Listed; N] {
    let mut out = [Listed {
        name: "",
        description: "",
    }; N];
    let mut i = 0;
    while i < GENERATORS.len() {
        out[i] = Listed {
            name: GENERATORS[i].name,
            description: GENERATORS[i].description,
        };
        i += 1;
    }
    let mut j = 0;
    while j < FORMS.len() {
        out[i + j] = FORMS[j];
        j += 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_is_listed_once() {
        assert_eq!(BUILT_INS.len(), GENERATORS.len() + FORMS.len());
        for (i, b) in BUILT_INS.iter().enumerate() {
            assert!(!b.description.is_empty(), "{}", b.name);
            let first = BUILT_INS.iter().position(|o| o.name == b.name);
            assert_eq!(
                first,
                Some(i),
                "`{}` is listed twice: a row would be shadowed",
                b.name
            );
        }
    }
}
