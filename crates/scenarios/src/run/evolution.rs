//! What a front run measures of a state beyond the deposit (DESIGN.md §5): the free face
//! judged where it is exposed, the two drift bars, and whether the cliff's evolution has
//! ended (the free face buried by its scree).
//!
//! Bulking is a result (the debris's area over its particles' initial area, which the
//! Fisher-Lehmann comparison takes as its k); drift is what it does not explain:
//!
//! - the **undisturbed zone** (the particles displaced by at most the debris threshold)
//!   keeps its area: its meshed cells against its particles' nominal area Σ m/ρ, within
//!   [`UNDISTURBED_DRIFT_BAR`];
//! - the **whole body's** area change since the start, less what the debris's bulking adds
//!   (its meshed cells less their nominal area), over the starting area, within
//!   [`UNEXPLAINED_DRIFT_BAR`]. Debris in no triangle has no cell: its nominal area counts
//!   as lost.

use serde::Serialize;
use talus_pfem::Simulation;

use crate::deposit::{Deposit, DepositError, PARALLEL_TOLERANCE_DEG};

/// The free face is judged where it is exposed over at least this fraction of H.
pub const FACE_EXPOSED_RATIO: f64 = 0.2;

/// The bar of the undisturbed zone's area drift (relative).
pub const UNDISTURBED_DRIFT_BAR: f64 = 0.01;

/// The bar of the body's area change that bulking does not explain (relative to the start).
pub const UNEXPLAINED_DRIFT_BAR: f64 = 0.03;

/// The two drift bars of a state.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct DriftSummary {
    /// The undisturbed zone's meshed area (m² per metre).
    pub undisturbed_area: f64,
    /// The nominal area Σ m/ρ of the same particles (m² per metre).
    pub undisturbed_nominal_area: f64,
    /// undisturbed_area / undisturbed_nominal_area − 1.
    pub undisturbed_drift: f64,
    /// |undisturbed_drift| within [`UNDISTURBED_DRIFT_BAR`].
    pub undisturbed_within_bar: bool,
    /// The meshed debris's area less its nominal area: what its bulking adds (m² per metre).
    pub bulking_area: f64,
    /// The nominal area of debris in no triangle (m² per metre).
    pub free_debris_nominal_area: f64,
    /// The body's area now less at the start (m² per metre).
    pub area_change: f64,
    /// (area_change − bulking_area) / the starting area.
    pub unexplained_drift: f64,
    /// |unexplained_drift| within [`UNEXPLAINED_DRIFT_BAR`].
    pub unexplained_within_bar: bool,
}

/// The drift bars of `sim`, whose body had the area `area0` at the start; debris is what
/// moved more than `threshold` (m).
pub fn drift(sim: &Simulation, threshold: f64, area0: f64) -> DriftSummary {
    let p = sim.particles();
    let areas = sim.cells().areas();
    let (mut und, mut und0, mut deb, mut deb0, mut free0) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for k in 0..p.len() {
        let nominal = p.mass[k] / sim.materials()[p.material[k]].density();
        let debris = p.displacement[k][0].hypot(p.displacement[k][1]) > threshold;
        match (debris, areas[k] > 0.0) {
            (false, true) => (und, und0) = (und + areas[k], und0 + nominal),
            (true, true) => (deb, deb0) = (deb + areas[k], deb0 + nominal),
            (true, false) => free0 += nominal,
            (false, false) => {}
        }
    }
    let undisturbed_drift = if und0 > 0.0 { und / und0 - 1.0 } else { 0.0 };
    let area_change = sim.area() - area0;
    let bulking_area = deb - deb0;
    let unexplained_drift = (area_change - bulking_area) / area0;
    DriftSummary {
        undisturbed_area: und,
        undisturbed_nominal_area: und0,
        undisturbed_drift,
        undisturbed_within_bar: undisturbed_drift.abs() <= UNDISTURBED_DRIFT_BAR,
        bulking_area,
        free_debris_nominal_area: free0,
        area_change,
        unexplained_drift,
        unexplained_within_bar: unexplained_drift.abs() <= UNEXPLAINED_DRIFT_BAR,
    }
}

/// The free face where it is exposed over at least [`FACE_EXPOSED_RATIO`] H.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct FaceJudgement {
    /// The exposed height, crest to scree top (m).
    pub exposed_height: f64,
    /// The free face's angle over the horizontal (degrees).
    pub angle_deg: f64,
    /// The angle minus the original face's (degrees).
    pub deviation_deg: f64,
    /// Within [`PARALLEL_TOLERANCE_DEG`] of the original face.
    pub parallel: bool,
}

/// The free face of a deposit: the exposed height (crest to scree top, m; `None` without a
/// crest) and its judgement where exposed over [`FACE_EXPOSED_RATIO`] H with a fitted face.
pub fn free_face(d: &Deposit, base_level: f64) -> (Option<f64>, Option<FaceJudgement>) {
    let Some(crest) = d.crest else {
        return (None, None);
    };
    let exposed = (crest[1] - (base_level + d.scree_top)).max(0.0);
    let judged = (exposed >= FACE_EXPOSED_RATIO * d.height)
        .then_some(d.face.as_ref())
        .flatten()
        .map(|f| {
            let deviation_deg = f.angle_deg - d.original_face_angle_deg;
            FaceJudgement {
                exposed_height: exposed,
                angle_deg: f.angle_deg,
                deviation_deg,
                parallel: deviation_deg.abs() <= PARALLEL_TOLERANCE_DEG,
            }
        });
    (Some(exposed), judged)
}

/// Whether the free face is buried, the first half of the end of the evolution:
/// [`Deposit::face_buried`], or no undisturbed particle at all.
pub fn buried(deposit: &Result<Deposit, DepositError>, base_level: f64, spacing: f64) -> bool {
    match deposit {
        Ok(d) => d.face_buried(base_level, spacing),
        Err(DepositError::NoUndisturbed { .. }) => true,
        Err(_) => false,
    }
}
