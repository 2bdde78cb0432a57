//! The export and import of a module set's networks as NEAT 1.2 genome files, one per behaviour,
//! named as in the reference `gen/` directory ([`NEAT_FILE_NAMES`]).

use super::{Module, ModuleError, ModuleSet, N_MODULES, NEAT_FILE_NAMES, Provenance};
use sim_core::controllers::neural::{read_neat_genome, write_neat_genome};
use std::path::{Path, PathBuf};

impl ModuleSet {
    /// Writes module `behaviour_id` as the NEAT 1.2 genome file `dir/<name>` (names in
    /// [`NEAT_FILE_NAMES`]; genome id 1), creating `dir` if needed, and returns the file's path.
    ///
    /// # Panics
    /// As [`ModuleSet::network`].
    pub fn export_neat(
        &self,
        behaviour_id: usize,
        dir: impl AsRef<Path>,
    ) -> Result<PathBuf, ModuleError> {
        let network = self.network(behaviour_id);
        let dir = dir.as_ref();
        let path = dir.join(NEAT_FILE_NAMES[behaviour_id]);
        let io = |source| ModuleError::Io {
            file: path.display().to_string(),
            source,
        };
        std::fs::create_dir_all(dir).map_err(io)?;
        std::fs::write(&path, write_neat_genome(&network, 1)).map_err(io)?;
        Ok(path)
    }

    /// Writes all six modules as NEAT genome files under `dir`, as [`ModuleSet::export_neat`];
    /// returns the paths in behaviour-id order.
    pub fn export_neat_all(&self, dir: impl AsRef<Path>) -> Result<Vec<PathBuf>, ModuleError> {
        (0..N_MODULES)
            .map(|k| self.export_neat(k, dir.as_ref()))
            .collect()
    }

    /// Reads the six NEAT genome files `dir/exploration` ... `dir/repulsion` (any NEAT 1.2
    /// perceptron genome, see [`read_neat_genome`]) into a validated set; `provenance[k]` is the
    /// provenance of behaviour `k`, since genome files carry none.
    pub fn import_neat(
        dir: impl AsRef<Path>,
        provenance: [Provenance; N_MODULES],
    ) -> Result<ModuleSet, ModuleError> {
        let dir = dir.as_ref();
        let mut modules = Vec::with_capacity(N_MODULES);
        for (k, provenance) in provenance.into_iter().enumerate() {
            let path = dir.join(NEAT_FILE_NAMES[k]);
            let file = path.display().to_string();
            let text = std::fs::read_to_string(&path).map_err(|source| ModuleError::Io {
                file: file.clone(),
                source,
            })?;
            let network =
                read_neat_genome(&text).map_err(|source| ModuleError::Neat { file, source })?;
            modules.push(Module::new(k, &network, provenance));
        }
        ModuleSet::new(modules, &dir.display().to_string())
    }
}
