//! The floor of the step judge's discrete outcomes: the reference's own
//! outcomes when every action is perturbed by
//! [`contact_report::FLOOR_PERTURBATION`], far below any step's error. An
//! episode some perturbation turns another way is chaotic there; a
//! candidate's changed outcome on any other episode is the step's
//! (`fidelity --floor-perturbations K`).

use super::outcome::Outcome;
use super::paths::run_path;
use super::{contact_report, Episode};
use crate::env::EnvModel;
use crate::error::Result;
use std::sync::Arc;

/// The reference's own outcomes under perturbed actions.
pub(super) struct Floor {
    /// Share of the episodes whose outcome some perturbation changed.
    pub(super) share: f64,
    /// Those episodes (`label: reference -> perturbed (k of n)`).
    pub(super) differing: Vec<String>,
    /// Per episode: whether some perturbation changed its outcome.
    chaotic: Vec<bool>,
    /// Perturbations per episode.
    pub(super) perturbations: usize,
}

impl Floor {
    /// Runs every episode `perturbations` times on `model`, each with its
    /// own perturbation (seeded per episode and run from `first_seed`; the
    /// first run's draw is the one-perturbation floor's), against the
    /// reference outcomes `reference` of the episodes labelled `labels`.
    pub(super) fn measure(
        model: &Arc<EnvModel>,
        episodes: &[Episode],
        labels: &[String],
        reference: &[Outcome],
        first_seed: u64,
        perturbations: usize,
    ) -> Result<Floor> {
        let mut perturbed = Vec::with_capacity(episodes.len());
        for (e, ep) in episodes.iter().enumerate() {
            let mut runs = Vec::with_capacity(perturbations);
            for p in 0..perturbations as u64 {
                let seed = first_seed ^ ((e as u64) << 20) ^ (p << 40);
                let actions = contact_report::perturbed_actions(&ep.actions, seed);
                runs.push(
                    run_path(model, &actions, false)?
                        .outcome
                        .unwrap_or_default(),
                );
            }
            perturbed.push(runs);
        }
        let (chaotic, differing) = floor_changes(labels, reference, &perturbed);
        Ok(Floor {
            share: chaotic.iter().filter(|&&c| c).count() as f64 / labels.len().max(1) as f64,
            differing,
            chaotic,
            perturbations,
        })
    }

    /// The candidate's changed outcomes this floor does not explain.
    pub(super) fn unexplained(
        &self,
        labels: &[String],
        reference: &[Outcome],
        candidate: &[Outcome],
    ) -> Vec<String> {
        unexplained(labels, reference, candidate, &self.chaotic)
    }
}

/// The reference's outcomes under several perturbations of each episode:
/// the episodes some perturbation turned another way (`chaotic`), and for
/// each the first such change (`label: reference -> perturbed`).
/// `perturbed[e]` holds episode `e`'s outcomes, one per perturbation.
fn floor_changes(
    labels: &[String],
    reference: &[Outcome],
    perturbed: &[Vec<Outcome>],
) -> (Vec<bool>, Vec<String>) {
    let mut chaotic = Vec::with_capacity(labels.len());
    let mut changes = Vec::new();
    for ((label, r), runs) in labels.iter().zip(reference).zip(perturbed) {
        let first = runs.iter().find(|o| *o != r);
        chaotic.push(first.is_some());
        if let Some(o) = first {
            let flips = runs.iter().filter(|o| *o != r).count();
            changes.push(format!(
                "{label}: {} -> {} ({flips} of {})",
                r.label(),
                o.label(),
                runs.len()
            ));
        }
    }
    (chaotic, changes)
}

/// The episodes whose candidate outcome differs from the reference's
/// although the reference kept its outcome under every perturbation
/// (`chaotic[e]` false), as `label: reference -> candidate`.
fn unexplained(
    labels: &[String],
    reference: &[Outcome],
    candidate: &[Outcome],
    chaotic: &[bool],
) -> Vec<String> {
    labels
        .iter()
        .zip(reference.iter().zip(candidate))
        .zip(chaotic)
        .filter(|((_, (a, b)), &c)| a != b && !c)
        .map(|((l, (a, b)), _)| format!("{l}: {} -> {}", a.label(), b.label()))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::outcome::CubeFate;
    use super::*;

    #[test]
    fn the_floor_explains_only_episodes_its_perturbations_turned() {
        let fate = Outcome::Cube;
        let labels: Vec<String> = (0..3).map(|k| format!("seed {k}")).collect();
        let reference = vec![
            fate(CubeFate::Moved),
            fate(CubeFate::Moved),
            fate(CubeFate::Off),
        ];
        // Seed 1 falls off under two of four perturbations; 0 and 2 never change.
        let perturbed = vec![
            vec![fate(CubeFate::Moved); 4],
            vec![
                fate(CubeFate::Moved),
                fate(CubeFate::Off),
                fate(CubeFate::Moved),
                fate(CubeFate::Off),
            ],
            vec![fate(CubeFate::Off); 4],
        ];
        let (chaotic, changes) = floor_changes(&labels, &reference, &perturbed);
        assert_eq!(chaotic, vec![false, true, false]);
        assert_eq!(changes, vec!["seed 1: moved -> off (2 of 4)".to_string()]);
        // A candidate that loses the cube on seeds 0 and 1: only seed 0's is the step's.
        let candidate = vec![
            fate(CubeFate::Off),
            fate(CubeFate::Off),
            fate(CubeFate::Off),
        ];
        assert_eq!(
            unexplained(&labels, &reference, &candidate, &chaotic),
            vec!["seed 0: moved -> off".to_string()]
        );
        assert!(unexplained(&labels, &reference, &reference, &chaotic).is_empty());
    }
}
