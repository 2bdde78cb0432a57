//! Every seed and random stream the coordinator derives, by name: the one place that decides
//! which seeds a design, an assessment, a module generation, a study or the evidence use.
//!
//! The values are those the project has always used (stores, shipped module sets and published
//! figures depend on them); the test below pins each derivation to its number. Each derivation
//! is a [`Purpose`] with its own constant, so two purposes never share a stream by accident.
//! Simulation runs then derive their own streams from the run seed (`sim_core::rng`).

use sim_core::rng::{Rng, Stream, derive_run_seed, mix64};

/// What a derived seed or stream is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Purpose {
    /// Iterated racing's generator: instance seeds, sampling, restarts.
    Racing,
    /// EvoStick's generator: initial population, mutation, generation seeds.
    Evolution,
    /// The fresh seeds on which a design's result is assessed (`design`, `experiment`).
    Assessment,
    /// The fresh seeds on which each module design is re-evaluated (module generation).
    ModuleReevaluation,
    /// The fresh seeds on which imported NEAT modules are evaluated (`modules import-neat`).
    ImportReevaluation,
    /// The seeds of `modules evidence`.
    Evidence,
    /// The random networks of `modules evidence`.
    EvidenceRandomNetworks,
    /// The runs of `bench`.
    Bench,
    /// The control software (its generators) and the run seeds of `model-check sample`.
    Equivalence,
    /// The members of a study's pseudo-reality ensemble (`study::ensemble`).
    EnsembleMember,
}

impl Purpose {
    /// The constant that separates this purpose's derivations from every other's.
    const fn salt(self) -> u64 {
        match self {
            Purpose::Racing => 0x1ACE,
            Purpose::Evolution => 0xE7051,
            Purpose::Assessment => 0xA55E_55ED_0000_0000,
            Purpose::ModuleReevaluation => 0x4EE7_A100,
            Purpose::ImportReevaluation => 0x1A90_87ED,
            Purpose::Evidence => 0xE71D_E4CE,
            Purpose::EvidenceRandomNetworks => 0xBAD0,
            Purpose::Bench => 0xBE4C,
            Purpose::Equivalence => 0xE9_0A1E,
            Purpose::EnsembleMember => 0xE45E_4B1E,
        }
    }
}

/// The sim-core stream number the optimizers' generators are derived under. It is the number of
/// [`Stream::Model`] because these generators were first derived with it; they never meet a
/// simulation's streams, which are derived from run seeds, not from job seeds.
const OPTIMIZER_STREAM: Stream = Stream::Model;

/// The generator of an optimizer (`Racing` or `Evolution`) of the job with seed `job_seed`.
pub fn optimizer_rng(purpose: Purpose, job_seed: u64) -> Rng {
    debug_assert!(matches!(purpose, Purpose::Racing | Purpose::Evolution));
    Rng::stream(job_seed, OPTIMIZER_STREAM, purpose.salt())
}

/// Seed `index` of the fresh seeds of `purpose` (assessment, re-evaluation, evidence) for a job,
/// generation or command of seed `seed`.
pub fn run_seed(purpose: Purpose, seed: u64, index: u64) -> u64 {
    debug_assert!(!matches!(
        purpose,
        Purpose::Racing
            | Purpose::Evolution
            | Purpose::EvidenceRandomNetworks
            | Purpose::Bench
            | Purpose::EnsembleMember
    ));
    derive_run_seed(seed ^ purpose.salt(), index)
}

/// Run `index` of `arlequin eval --seed SEED --runs N` (also `render`'s run with index 0).
pub fn eval_run_seed(seed: u64, index: u64) -> u64 {
    derive_run_seed(seed, index)
}

/// Repetition `rep` of `arlequin bench`.
pub fn bench_seed(rep: u64) -> u64 {
    derive_run_seed(Purpose::Bench.salt(), rep)
}

/// Generator `index` of `arlequin bench --service --simulated-workers`: the random PFSMs whose
/// run times are measured (`index` below 2^32) and each simulated worker's delays (above).
pub fn bench_rng(index: u64) -> Rng {
    Rng::stream(Purpose::Bench.salt(), OPTIMIZER_STREAM, index)
}

/// The generator of random network `index` of behaviour `behaviour` in `modules evidence`.
pub fn evidence_network_rng(seed: u64, behaviour: usize, index: usize) -> Rng {
    let index = Purpose::EvidenceRandomNetworks.salt() + (behaviour * 100_000 + index) as u64;
    Rng::stream(seed, OPTIMIZER_STREAM, index)
}

/// The generator of control software `index` of `model-check sample --controllers-seed SEED`
/// (PFSMs below 2^32, networks above).
pub fn equivalence_rng(seed: u64, index: u64) -> Rng {
    Rng::stream(seed ^ Purpose::Equivalence.salt(), OPTIMIZER_STREAM, index)
}

/// The generator of the permutation test of cell `cell` in `model-check compare`.
pub fn equivalence_permutation_rng(cell: u64) -> Rng {
    Rng::stream(Purpose::Equivalence.salt(), Stream::Controller, cell)
}

/// The seed of EvoStick design `design` of behaviour `behaviour` in a module generation of master
/// seed `master`.
pub fn module_design_seed(master: u64, behaviour: usize, design: u32) -> u64 {
    mix64(master ^ mix64(behaviour as u64 * 1000 + u64::from(design)))
}

/// The seed of design `design` of method `method` (index in the method list) on mission
/// `mission` (index in [`sim_core::MISSIONS`]) in a study of seed `seed`.
pub fn study_design_seed(seed: u64, method: usize, mission: usize, design: u32) -> u64 {
    let cell = ((method as u64) << 48) | ((mission as u64) << 32) | u64::from(design);
    mix64(seed ^ mix64(cell))
}

/// The seed of member `member` (from 0) of the pseudo-reality ensemble of a study of seed `seed`.
/// It depends on nothing else, so member `k` is the same in every study of that seed, whatever
/// the number of members.
pub fn ensemble_member_seed(seed: u64, member: u32) -> u64 {
    mix64(seed ^ Purpose::EnsembleMember.salt() ^ mix64(u64::from(member)))
}

/// The generator that draws the parameters of the ensemble member of seed `member_seed`.
pub fn ensemble_member_rng(member_seed: u64) -> Rng {
    Rng::stream(
        member_seed,
        OPTIMIZER_STREAM,
        Purpose::EnsembleMember.salt(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_derivation_keeps_its_value() {
        let first = |mut r: Rng| r.next_u64();
        assert_eq!(
            first(optimizer_rng(Purpose::Racing, 7)),
            first(Rng::stream(7, Stream::Model, 0x1ACE))
        );
        assert_eq!(
            first(optimizer_rng(Purpose::Evolution, 7)),
            first(Rng::stream(7, Stream::Model, 0xE7051))
        );
        let pinned = [
            (Purpose::Assessment, 0xA55E_55ED_0000_0000u64),
            (Purpose::ModuleReevaluation, 0x4EE7_A100),
            (Purpose::ImportReevaluation, 0x1A90_87ED),
            (Purpose::Evidence, 0xE71D_E4CE),
            (Purpose::Equivalence, 0xE9_0A1E),
        ];
        for (purpose, salt) in pinned {
            assert_eq!(
                run_seed(purpose, 9, 3),
                derive_run_seed(9 ^ salt, 3),
                "{purpose:?}"
            );
        }
        assert_eq!(eval_run_seed(5, 2), derive_run_seed(5, 2));
        assert_eq!(bench_seed(4), derive_run_seed(0xBE4C, 4));
        assert_eq!(
            first(bench_rng(6)),
            first(Rng::stream(0xBE4C, Stream::Model, 6))
        );
        assert_eq!(
            first(evidence_network_rng(1, 2, 3)),
            first(Rng::stream(1, Stream::Model, 0xBAD0 + 200_003))
        );
        assert_eq!(
            first(equivalence_rng(1, 2)),
            first(Rng::stream(1 ^ 0xE9_0A1E, Stream::Model, 2))
        );
        assert_eq!(
            first(equivalence_permutation_rng(4)),
            first(Rng::stream(0xE9_0A1E, Stream::Controller, 4))
        );
        assert_eq!(module_design_seed(1, 2, 3), mix64(1 ^ mix64(2003)));
        assert_eq!(
            study_design_seed(7, 1, 0, 3),
            mix64(7 ^ mix64((1 << 48) | 3))
        );
        assert_eq!(
            ensemble_member_seed(7, 2),
            mix64(7 ^ 0xE45E_4B1E ^ mix64(2))
        );
        assert_eq!(
            first(ensemble_member_rng(5)),
            first(Rng::stream(5, Stream::Model, 0xE45E_4B1E))
        );
    }

    #[test]
    fn purposes_have_distinct_salts() {
        let all = [
            Purpose::Racing,
            Purpose::Evolution,
            Purpose::Assessment,
            Purpose::ModuleReevaluation,
            Purpose::ImportReevaluation,
            Purpose::Evidence,
            Purpose::EvidenceRandomNetworks,
            Purpose::Bench,
            Purpose::Equivalence,
            Purpose::EnsembleMember,
        ];
        for (i, a) in all.iter().enumerate() {
            for b in &all[i + 1..] {
                assert_ne!(a.salt(), b.salt(), "{a:?} and {b:?}");
            }
        }
    }
}
