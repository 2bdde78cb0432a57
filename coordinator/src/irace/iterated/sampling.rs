//! Sampling of an iteration's new configurations: uniform in the first iteration, then from the
//! elites' models (parents drawn by rank), with irace's soft restart.

use super::{IteratedRacing, Known};
use crate::irace::UniformSource;
use crate::irace::model::{Model, sample_allowed, similar};
use crate::irace::model_factors::parent_weights;
use crate::optimizer::Candidate;
use crate::space::Configuration;
use sim_core::rng::Rng;

struct Src<'a>(&'a mut Rng);

impl UniformSource for Src<'_> {
    fn uniform(&mut self) -> f64 {
        self.0.uniform()
    }
}

impl IteratedRacing {
    /// Samples `n` new configurations (uniformly in the first iteration, else from the updated
    /// models of parents drawn by rank), with the soft restart, and registers them.
    pub(super) fn sample_new(&mut self, n: u64) -> Result<Vec<u64>, String> {
        let mut configs: Vec<(Configuration, Option<u64>)> = Vec::new();
        if self.j == 1 {
            for _ in 0..n {
                configs.push((
                    sample_allowed(&self.space, None, &mut Src(&mut self.rng))?,
                    None,
                ));
            }
        } else {
            self.update_models(n);
            configs = self.sample_from_models(n)?;
            if self.options.soft_restart && self.restart_needed(&configs) {
                configs = self.sample_from_models(n)?;
            }
        }
        let mut ids = Vec::with_capacity(configs.len());
        for (config, parent) in configs {
            let (control, text) = (self.decode)(&self.space, &config)?;
            let id = self.known.len() as u64;
            self.known.push(Known {
                config,
                candidate: Candidate { id, control, text },
                parent,
            });
            ids.push(id);
        }
        Ok(ids)
    }

    fn update_models(&mut self, n_new: u64) {
        for &e in &self.elites {
            let mut model = match self.models.get(&e) {
                Some(m) => m.clone(),
                None => match self.known[e as usize]
                    .parent
                    .and_then(|p| self.models.get(&p))
                {
                    Some(m) => m.clone(),
                    None => Model::initial(&self.space, &self.known[e as usize].config),
                },
            };
            model.update(
                &self.space,
                &self.known[e as usize].config,
                self.j,
                self.n_iter,
                n_new,
                self.options.elitist,
            );
            self.models.insert(e, model);
        }
    }

    fn sample_from_models(&mut self, n: u64) -> Result<Vec<(Configuration, Option<u64>)>, String> {
        let weights = parent_weights(self.elites.len());
        let mut out = Vec::new();
        for _ in 0..n {
            let u = self.rng.uniform();
            let mut acc = 0.0;
            let mut k = self.elites.len() - 1;
            for (r, w) in weights.iter().enumerate() {
                acc += w;
                if u < acc {
                    k = r;
                    break;
                }
            }
            let parent = self.elites[k];
            let config = sample_allowed(
                &self.space,
                self.models.get(&parent),
                &mut Src(&mut self.rng),
            )?;
            out.push((config, Some(parent)));
        }
        Ok(out)
    }

    /// irace's soft restart: if two configurations of elites + new are similar, the models of
    /// everything involved (a new configuration stands for its parent) are widened; the caller
    /// then samples all new configurations again.
    fn restart_needed(&mut self, new: &[(Configuration, Option<u64>)]) -> bool {
        let threshold = 10f64.powi(-(self.space.digits as i32));
        let mut pool: Vec<(&Configuration, u64)> = self
            .elites
            .iter()
            .map(|&e| (&self.known[e as usize].config, e))
            .collect();
        pool.extend(new.iter().map(|(c, p)| (c, p.unwrap_or(0))));
        let mut involved: Vec<u64> = Vec::new();
        for a in 0..pool.len() {
            for b in a + 1..pool.len() {
                if similar(&self.space, pool[a].0, pool[b].0, threshold) {
                    involved.push(pool[a].1);
                    involved.push(pool[b].1);
                }
            }
        }
        involved.sort_unstable();
        involved.dedup();
        for id in &involved {
            if let Some(m) = self.models.get_mut(id) {
                m.soft_restart(&self.space, new.len() as u64);
            }
        }
        !involved.is_empty()
    }
}
