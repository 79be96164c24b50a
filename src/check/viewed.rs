//! Any check through a view of the generator (`view=fold=1` in a check's parameters): the
//! way a profile looks at the low bits of every generator it runs (PractRand runs its core
//! tests on Low1/Low4/Low8/Low16 folds at once) without a second spec per generator.
//!
//! The check sees the viewed words and a spec that names the view, so checks that need the
//! generator's structure (period theory, the spectral test) skip a view with their reason.
//! Its derived seed comes from its parameters, view included, so the viewed and the plain
//! instance of one check draw unrelated streams.

use super::api::{Check, CheckInput, Counted, Split};
use crate::Result;
use crate::generator::Generator;
use crate::generator::draw::StreamNeed;
use crate::generator::view::{View, ViewGenerator};
use crate::outcome::Outcome;
use crate::spec::GeneratorSpec;
use crate::tally::Tally;
use std::collections::BTreeMap;

impl Viewed {
    /// Call `f` with the inner check and an input reading the view of `input`'s generator;
    /// `Err(skipped)` when the view does not apply to it.
    fn through_view<T>(
        &self,
        input: &mut CheckInput<'_>,
        f: impl FnOnce(&dyn Check, &mut CheckInput<'_>) -> Result<T>,
    ) -> Result<std::result::Result<T, Outcome>> {
        let spec = GeneratorSpec::View {
            view: self.view,
            inner: Box::new(input.spec.clone()),
        };
        let mut g = match ViewGenerator::new(self.view, &mut *input.generator) {
            Ok(g) => g,
            Err(e) => return Ok(Err(Outcome::skipped(format!("not applicable: {e}")))),
        };
        f(
            self.inner.as_ref(),
            &mut CheckInput {
                spec: &spec,
                generator: &mut g,
                seed: input.seed,
                run_samples: input.run_samples,
                bands: input.bands,
                progress: input.progress,
            },
        )
        .map(Ok)
    }

    /// The source words of a tally's view words (a tally of this check counts whole source
    /// words, see `split`).
    fn words_of(&self, tally: &Tally) -> u64 {
        match self.view {
            View::Fold(k) => tally.words.saturating_mul(32 / k as u64),
            View::Halves => tally.words / 2,
            _ => tally.words,
        }
    }

    /// Samples as `run` reports them: the source's words, the view's own as a figure.
    fn source_samples(o: &mut Outcome, view_words: u64, source_words: u64) {
        if o.samples > 0 {
            *o = std::mem::replace(o, Outcome::new(crate::outcome::Verdict::Info))
                .figure("view_words", view_words);
            o.samples = source_words;
        }
    }
}

/// A check run on a view of the generator.
pub struct Viewed {
    /// The view.
    pub view: View,
    /// The check.
    pub inner: Box<dyn Check>,
}

impl Check for Viewed {
    fn id(&self) -> &'static str {
        self.inner.id()
    }

    fn params(&self) -> BTreeMap<String, serde_json::Value> {
        let mut p = self.inner.params();
        p.insert("view".into(), self.view.to_string().into());
        p
    }

    fn stream(&self) -> StreamNeed {
        self.inner.stream()
    }

    /// The inner check's words, in source words: a fold of K bits reads 32/K source words
    /// per word, `halves` half a word.
    fn cost_per_word(&self) -> u64 {
        self.inner.cost_per_word()
    }

    fn words_needed(&self) -> u64 {
        let w = self.inner.words_needed();
        match self.view {
            View::Fold(k) => w.saturating_mul(32 / k as u64),
            View::Halves => w.div_ceil(2),
            _ => w,
        }
    }

    /// The inner check's units, in source words: additive when each unit is a whole number
    /// of source words (so a shard's first unit starts on a source word).
    fn split(&self, g: &mut dyn Generator) -> Option<Split> {
        let mut v = ViewGenerator::new(self.view, &mut *g).ok()?;
        let inner = self.inner.split(&mut v)?;
        Some(Split {
            units: inner.units,
            words_per_unit: v.source_words_for(inner.words_per_unit)?,
        })
    }

    fn count(&self, input: &mut CheckInput<'_>, units: u64) -> Result<Counted> {
        self.through_view(input, |check, input| check.count(input, units))
            .map(|c| match c {
                Ok(Counted::Tally(t)) => Counted::Tally(t),
                Ok(Counted::Done(o)) | Err(o) => Counted::Done(o),
            })
    }

    fn judge(&self, input: &mut CheckInput<'_>, tally: &Tally) -> Result<Outcome> {
        let mut o = self
            .through_view(input, |check, input| check.judge(input, tally))?
            .unwrap_or_else(|o| o);
        Self::source_samples(&mut o, tally.words, self.words_of(tally));
        Ok(o)
    }

    fn run(&self, input: &mut CheckInput<'_>) -> Result<Outcome> {
        let spec = GeneratorSpec::View {
            view: self.view,
            inner: Box::new(input.spec.clone()),
        };
        let mut g = match ViewGenerator::new(self.view, &mut *input.generator) {
            Ok(g) => g,
            Err(e) => return Ok(Outcome::skipped(format!("not applicable: {e}"))),
        };
        let mut o = self.inner.run(&mut CheckInput {
            spec: &spec,
            generator: &mut g,
            seed: input.seed,
            run_samples: input.run_samples,
            bands: input.bands,
            progress: input.progress,
        })?;
        // Samples are the source's words (what a stream has to supply); the view's own words
        // are a figure.
        if o.samples > 0 {
            let view_words = o.samples;
            o = o.figure("view_words", view_words);
            o.samples = g.source_words();
        }
        Ok(o)
    }
}
