//! The final deposit of a transport-limited cliff (paper section 6, figs. 12 and 14):
//! which particles slid, the angle of the scree they made, the face left above it, the
//! crest's retreat, the bulking of the debris, and the rock core beneath the scree set
//! against the Fisher-Lehmann reference ([`crate::fisher_lehmann`]).
//!
//! Under transport-limited conditions the debris of every landslide stays at the toe and
//! piles up as a scree; the paper reports that the final scree lies at about 30° over the
//! horizontal, that the free face from the crest down to the rear of the debris stays
//! parallel to the original face (fig. 12), and compares the undisturbed zone with the
//! Fisher-Lehmann model (fig. 14). [`analyse`] measures these on the particles of a run,
//! as a pure function over plain slices, so it works on a simulation's end state and on
//! synthetic particle sets alike.
//!
//! Frame: the cliff faced −x with its toe at (`toe_x`, `base_level`) and its level top at
//! `base_level + height`; the debris lies at x below the current face. All lengths in
//! metres, areas in m² per metre of cliff, angles in degrees over the horizontal.
//!
//! What is measured, and how the points are chosen (h the mean particle spacing; a particle
//! is *meshed* when some triangle uses it):
//!
//! - **Debris**: the particles whose accumulated displacement exceeds the threshold
//!   (the failure criterion's crest displacement, 3.5·10⁻³ H, in the paper's runs);
//!   everything else is the **undisturbed** zone (fig. 12: blue and red).
//! - **Crest**: the leftmost meshed free-boundary undisturbed particle within h/2 of the top
//!   level; the **crest retreat** is its distance behind the original crest
//!   (`toe_x + height · cot β₀`, β₀ the original face angle).
//! - **Scree surface**: the upper envelope of the debris in x-bins of width h. In each bin
//!   the highest meshed free-boundary debris particle is a candidate; it is kept when no
//!   meshed particle of the bin (debris or rock) lies more than h above it (so a bin whose
//!   highest boundary particle is on the underside of the pile, or a bin under the exposed
//!   face, is left out) and when it lies left of the crest (debris left on the top is not
//!   scree). The kept points are cut into runs where the envelope breaks (a gap of more
//!   than [`RUN_BIN_GAP`] bins, or a step between neighbours steeper than any scree:
//!   [`RUN_RISE_SPACINGS`], [`RUN_RISE_SLOPE`]), and the run with the most points among
//!   those that reach the base (within [`RUN_BASE_SPACINGS`] spacings) is the scree, so
//!   that debris left on the lip or lying on the face is not taken for the scree; without
//!   such a run there is no scree.
//!   The lowest and highest points of that run span the scree's height; the top one is
//!   the **scree top**, where the debris meets the face. The end [`TRIM_FRACTION`] of that
//!   height is dropped at both ends (the toe rounds off, the top bends into the face), and a
//!   straight line is fitted to the rest ([`LineFit`]: orthogonal least squares, then one
//!   re-fit without the points farther from the line than 3 robust standard deviations or
//!   h/2, whichever is larger).
//! - **Free face**: between the scree top and the crest, in y-bins of width h, the leftmost
//!   meshed free-boundary undisturbed particle, kept when no meshed particle of the bin lies
//!   more than h to its left (it is exposed). The end [`TRIM_FRACTION`] of the face's
//!   height is dropped at both ends (the crest's corner and the foot against the scree
//!   round off) and a line is fitted as for the scree. Absent when fewer than
//!   [`MIN_FIT_POINTS`] remain: the scree covers the face, or there is no crest.
//! - **Rock face**: the face of the undisturbed zone in the upper half of the cliff, exposed
//!   or covered: in y-bins of width h from H/2 to the crest (the top level without a crest),
//!   the leftmost meshed undisturbed particle, the end [`TRIM_FRACTION`] of that height
//!   dropped at both ends and a line fitted as for the scree. Where the debris of the face
//!   slides down over the rock as a skin, the free face above is covered (absent) while the
//!   rock face beneath it is still there; the paper's fig. 12 draws the sliding mass over
//!   it. Absent when fewer than [`MIN_FIT_POINTS`] remain.
//! - **Bulking** k: the current area of the meshed debris over its initial area
//!   (mass/density). Debris particles in no triangle (thrown clear of the mesh) have no
//!   current cell and are left out of both sums; they are counted in
//!   [`Deposit::free_debris`] and in the eroded area.
//! - **Core**: the boundary of the undisturbed zone against the debris below the scree
//!   top: in each y-bin of width h from the base to the scree top, the leftmost undisturbed
//!   particle that shares a triangle with a debris particle. Taking the leftmost drops rock
//!   next to a stray debris particle inside the cliff; asking for a debris neighbour drops
//!   the cliff's far side, which is the leftmost rock of a bin that holds no row of the
//!   interface. Being particles, not the interface itself, the core points lie up to about
//!   h/2 inside the rock.
//! - **Fisher-Lehmann**: the reference with the run's height, the original face angle and
//!   the measured scree angle and bulking. Its core below a scree top at y is the same curve
//!   whatever the final state, so the measured core is compared with the model's core up to
//!   the measured scree top: the run may have stopped before the scree reached the crest.
//!   The comparison is the mean distance of the core points to that curve, in metres and
//!   over H; for a core that follows the model exactly it is about 0.4 h, the offset of the
//!   rock particles from the interface, not 0.

use crate::fisher_lehmann::{FisherLehmann, FisherLehmannError};
use std::collections::BTreeMap;
use talus_pfem::geometry::{Point, crest};

/// The fraction of a fitted surface's height dropped at each end before the fit (the
/// scree's toe and top, the face's foot and crest).
pub const TRIM_FRACTION: f64 = 0.15;

/// The fewest points a line is fitted to.
pub const MIN_FIT_POINTS: usize = 3;

/// The scree's envelope is cut where the next x-bin with a point lies more than this many
/// bins further on (one empty bin is a gap in the pile's surface, not its end).
pub const RUN_BIN_GAP: i64 = 2;

/// The scree's envelope is cut where two neighbouring points differ in height by more than
/// this many spacings plus [`RUN_RISE_SLOPE`] times their horizontal distance.
pub const RUN_RISE_SPACINGS: f64 = 2.0;

/// A run of the scree's envelope reaches the base when its lowest point lies within this
/// many spacings of the base's level.
pub const RUN_BASE_SPACINGS: f64 = 2.0;

/// The slope (rise over run) beyond the allowance of [`RUN_RISE_SPACINGS`] at which the
/// scree's envelope is cut: 2, about 63°, steeper than any debris rests.
pub const RUN_RISE_SLOPE: f64 = 2.0;

/// The largest difference (degrees) between the free face's angle and the original face's
/// for the face to count as parallel to it (the paper's observation, section 6).
pub const PARALLEL_TOLERANCE_DEG: f64 = 10.0;

/// The particles at the end of a run, and the cliff they started as.
///
/// All per-particle slices have the length of `position`.
#[derive(Debug, Clone, Copy)]
pub struct DepositInput<'a> {
    /// Current positions (m).
    pub position: &'a [[f64; 2]],
    /// Initial (material) positions (m).
    pub initial_position: &'a [[f64; 2]],
    /// Accumulated displacements (m).
    pub displacement: &'a [[f64; 2]],
    /// Current cell areas (m² per metre), 0 for a particle in no triangle.
    pub area: &'a [f64],
    /// Initial areas, mass / density (m² per metre), > 0.
    pub initial_area: &'a [f64],
    /// The current mesh's triangles (particle indices).
    pub triangles: &'a [[usize; 3]],
    /// Whether each particle is on the free boundary of the current mesh.
    pub boundary: &'a [bool],
    /// The cliff height H (m), > 0.
    pub height: f64,
    /// The y of the base, the original toe's level (m).
    pub base_level: f64,
    /// The x of the original toe (m).
    pub toe_x: f64,
    /// The original face angle β₀ over the horizontal (degrees, in (0, 90]; 90 for the
    /// vertical cliff of the paper): the reference's face and the origin of the crest
    /// retreat.
    pub original_face_angle_deg: f64,
    /// The mean particle spacing h (m), > 0: the width of the bins.
    pub spacing: f64,
}

/// What can go wrong in [`analyse`]; each variant names the slice, parameter or surface.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DepositError {
    /// A per-particle slice does not have the length of `position`.
    #[error("{name} has {got} entries, expected {expected} (one per particle)")]
    LengthMismatch {
        /// The slice, e.g. `"displacement"`.
        name: &'static str,
        /// The number of particles (the length of `position`).
        expected: usize,
        /// Its length.
        got: usize,
    },
    /// A scalar parameter is out of range.
    #[error("{name} = {value}: must be {expected}")]
    InvalidParameter {
        /// The parameter, e.g. `"spacing"`, `"height"`, `"displaced_threshold"`.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The accepted range, in words.
        expected: &'static str,
    },
    /// A per-particle value is not finite, or out of range (a negative area, a
    /// non-positive initial area).
    #[error("{name}[{index}] = {value}: must be {expected}")]
    InvalidValue {
        /// The slice, e.g. `"position"`, `"initial_area"`.
        name: &'static str,
        /// The particle.
        index: usize,
        /// The offending value (a coordinate for a point).
        value: f64,
        /// The accepted range, in words.
        expected: &'static str,
    },
    /// A triangle uses an index that is not a particle.
    #[error("triangles[{triangle}] uses particle {index}, but there are {num_particles}")]
    TriangleIndex {
        /// The triangle.
        triangle: usize,
        /// The index it uses.
        index: usize,
        /// The number of particles.
        num_particles: usize,
    },
    /// No particle moved more than the threshold: there is no deposit.
    #[error("no debris: no particle moved more than {threshold} m")]
    NoDebris {
        /// The displacement threshold (m).
        threshold: f64,
    },
    /// Every particle moved more than the threshold: there is no undisturbed zone.
    #[error("no undisturbed particles: all moved more than {threshold} m")]
    NoUndisturbed {
        /// The displacement threshold (m).
        threshold: f64,
    },
    /// Too few points were selected to fit a surface.
    #[error("too few points to fit the {what}: {found}, at least {needed} needed")]
    TooFewPoints {
        /// The surface, `"scree"`.
        what: &'static str,
        /// The points selected.
        found: usize,
        /// The points needed ([`MIN_FIT_POINTS`]).
        needed: usize,
    },
}

/// A straight line fitted to surface points by orthogonal least squares.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LineFit {
    /// The line's angle over the horizontal (degrees), its direction taken upwards: in
    /// [0, 180], below 90 when it rises towards +x (a scree; a face leaning back into the
    /// cliff), 90 for a vertical line, above 90 for an overhang.
    pub angle_deg: f64,
    /// The root mean square of the points' perpendicular distances to the line (m).
    pub rms: f64,
    /// The centroid of the points, a point of the line (m).
    pub centroid: Point,
    /// The points the line was fitted to, outliers dropped (m).
    pub points: Vec<Point>,
    /// The number of selected points dropped as outliers.
    pub outliers: usize,
}

/// The measured deposit (see the [module](self) documentation for how each part is chosen).
#[derive(Debug, Clone, PartialEq)]
pub struct Deposit {
    /// Per particle: whether it is debris (moved more than the threshold).
    pub debris: Vec<bool>,
    /// The number of debris particles in no triangle (left out of the bulking).
    pub free_debris: usize,
    /// The scree's free surface.
    pub scree: LineFit,
    /// The height of the scree top above the base (m): the highest point of the envelope's
    /// run that is the scree.
    pub scree_top: f64,
    /// The height of that run's lowest point above the base (m): a scree rests on the base,
    /// within [`RUN_BASE_SPACINGS`] spacings of it.
    pub scree_bottom: f64,
    /// The exposed free face of the undisturbed zone above the scree, if there is one.
    pub face: Option<LineFit>,
    /// The exposed free-face points between the scree top and the crest, before the trim
    /// (0: no exposed undisturbed face is left, or there is no crest).
    pub face_exposed_points: usize,
    /// The face of the undisturbed zone in the upper half of the cliff, exposed or under
    /// debris, if there is one.
    pub rock_face: Option<LineFit>,
    /// The crest (m), if an undisturbed free-boundary particle lies at the top level.
    pub crest: Option<Point>,
    /// The horizontal distance of the crest behind the original crest (m).
    pub crest_retreat: Option<f64>,
    /// The bulking k: current area over initial area of the meshed debris.
    pub bulking: f64,
    /// The current area of the debris (m² per metre; free particles count 0).
    pub debris_area: f64,
    /// The initial area of the debris (m² per metre): the area of rock eroded.
    pub eroded_area: f64,
    /// How far behind the original face the erosion reached (m): the largest horizontal
    /// distance of a debris particle's initial position behind the original face.
    pub eroded_depth: f64,
    /// The core: the boundary of the undisturbed zone below the scree top (m), by height.
    pub core: Vec<Point>,
    /// The Fisher-Lehmann reference with the measured scree angle and bulking, or why it
    /// could not be built (a bulking below 1, a scree steeper than the original face).
    pub fisher_lehmann: Result<FisherLehmann, FisherLehmannError>,
    /// The mean distance (m) of the core points to the reference's core up to the scree
    /// top; `None` without a reference or core points.
    pub core_distance_mean: Option<f64>,
    /// [`Deposit::core_distance_mean`] over H.
    pub core_distance_mean_over_h: Option<f64>,
    /// The reference's crest retreat r(y) with its scree top at the measured one (m).
    pub reference_crest_retreat: Option<f64>,
    /// The original toe (`toe_x`, `base_level`) (m).
    pub toe: Point,
    /// The cliff height H (m).
    pub height: f64,
    /// The original face angle β₀ (degrees).
    pub original_face_angle_deg: f64,
}

/// The numbers of a [`Deposit`] for a run's summary.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DepositSummary {
    /// The number of debris particles.
    pub debris_particles: usize,
    /// The debris particles in no triangle.
    pub free_debris: usize,
    /// The scree angle over the horizontal (degrees).
    pub scree_angle_deg: f64,
    /// The RMS distance of the scree points to their line (m).
    pub scree_fit_rms: f64,
    /// The number of points of the scree fit.
    pub scree_points: usize,
    /// The scree top's height above the base (m).
    pub scree_top: f64,
    /// The free face's angle over the horizontal (degrees), if exposed.
    pub face_angle_deg: Option<f64>,
    /// The RMS distance of the face points to their line (m), if exposed.
    pub face_fit_rms: Option<f64>,
    /// The number of points of the face fit (0 without a face).
    pub face_points: usize,
    /// The rock face's angle over the horizontal (degrees): the face of the undisturbed zone
    /// in the upper half of the cliff, exposed or under debris.
    pub rock_face_angle_deg: Option<f64>,
    /// The number of points of the rock face fit (0 without one).
    pub rock_face_points: usize,
    /// The crest retreat (m), if there is a crest.
    pub crest_retreat: Option<f64>,
    /// The bulking k.
    pub bulking: f64,
    /// The debris's current area (m² per metre).
    pub debris_area: f64,
    /// The debris's initial area, the eroded area (m² per metre).
    pub eroded_area: f64,
    /// How far behind the original face the erosion reached (m).
    pub eroded_depth: f64,
    /// The number of core points.
    pub core_points: usize,
    /// The mean distance of the core to the Fisher-Lehmann core (m).
    pub core_distance_mean: Option<f64>,
    /// The same over H.
    pub core_distance_mean_over_h: Option<f64>,
    /// The Fisher-Lehmann crest retreat at the measured scree top (m).
    pub reference_crest_retreat: Option<f64>,
}

impl Deposit {
    /// The bulking k (the field [`Deposit::bulking`]).
    pub fn bulking(&self) -> f64 {
        self.bulking
    }

    /// The core points (the field [`Deposit::core`]), by height (m).
    pub fn core_points(&self) -> &[Point] {
        &self.core
    }

    /// The reference's core up to the measured scree top as n + 1 points in the run's
    /// frame (m), from the original toe up; empty without a reference.
    ///
    /// # Panics
    ///
    /// If `n` is 0.
    pub fn fisher_lehmann_profile(&self, n: usize) -> Vec<Point> {
        assert!(n > 0, "Fisher-Lehmann profile: needs at least one segment");
        match &self.fisher_lehmann {
            Ok(m) => m
                .core_profile_up_to(self.scree_top.clamp(0.0, m.height()), n)
                .into_iter()
                .map(|p| [p[0] + self.toe[0], p[1] + self.toe[1]])
                .collect(),
            Err(_) => Vec::new(),
        }
    }

    /// The scree angle over the horizontal (degrees).
    pub fn scree_angle_deg(&self) -> f64 {
        self.scree.angle_deg
    }

    /// Whether the scree buries the free face (the first half of the end of a cliff's
    /// evolution): the scree's top within `spacing` (m) of the crest's level, `base_level`
    /// (m) the base's y, or no exposed undisturbed face left (no crest, or no exposed face
    /// point). The scree's top counts only when its fit rises towards the face, at an angle
    /// in (0°, 90°): a fit of a few points that lies flat or falls is not a scree.
    pub fn face_buried(&self, base_level: f64, spacing: f64) -> bool {
        let Some(crest) = self.crest else {
            return true;
        };
        let rises = self.scree.angle_deg > 0.0 && self.scree.angle_deg < 90.0;
        (rises && base_level + self.scree_top >= crest[1] - spacing)
            || self.face_exposed_points == 0
    }

    /// The free face's angle over the horizontal (degrees), if exposed.
    pub fn face_angle_deg(&self) -> Option<f64> {
        self.face.as_ref().map(|f| f.angle_deg)
    }

    /// The free face's angle minus the original face's (degrees), if exposed.
    pub fn face_deviation_deg(&self) -> Option<f64> {
        self.face_angle_deg()
            .map(|a| a - self.original_face_angle_deg)
    }

    /// Whether the free face is parallel to the original face within
    /// [`PARALLEL_TOLERANCE_DEG`]; `None` without an exposed face.
    pub fn face_is_parallel(&self) -> Option<bool> {
        self.face_deviation_deg()
            .map(|d| d.abs() <= PARALLEL_TOLERANCE_DEG)
    }

    /// The mean distance (m) of the core points to the core of `model` up to the measured
    /// scree top (clamped to the model's height), in the model's frame (the original toe at
    /// the origin). `None` without core points.
    pub fn core_distance_to(&self, model: &FisherLehmann) -> Option<f64> {
        core_distance(&self.core, self.toe, model, self.scree_top)
    }

    /// The summary numbers.
    pub fn summary(&self) -> DepositSummary {
        DepositSummary {
            debris_particles: self.debris.iter().filter(|&&d| d).count(),
            free_debris: self.free_debris,
            scree_angle_deg: self.scree.angle_deg,
            scree_fit_rms: self.scree.rms,
            scree_points: self.scree.points.len(),
            scree_top: self.scree_top,
            face_angle_deg: self.face_angle_deg(),
            face_fit_rms: self.face.as_ref().map(|f| f.rms),
            face_points: self.face.as_ref().map_or(0, |f| f.points.len()),
            rock_face_angle_deg: self.rock_face.as_ref().map(|f| f.angle_deg),
            rock_face_points: self.rock_face.as_ref().map_or(0, |f| f.points.len()),
            crest_retreat: self.crest_retreat,
            bulking: self.bulking,
            debris_area: self.debris_area,
            eroded_area: self.eroded_area,
            eroded_depth: self.eroded_depth,
            core_points: self.core.len(),
            core_distance_mean: self.core_distance_mean,
            core_distance_mean_over_h: self.core_distance_mean_over_h,
            reference_crest_retreat: self.reference_crest_retreat,
        }
    }
}

/// Analyses the deposit: debris are the particles whose accumulated displacement exceeds
/// `displaced_threshold` (m; the paper's failure criterion uses 3.5·10⁻³ H). See the
/// [module](self) documentation for what is measured.
///
/// Errors: a slice of the wrong length, a bad parameter or value, a triangle index out of
/// range, no debris, no undisturbed particle, fewer than [`MIN_FIT_POINTS`] scree points.
pub fn analyse(
    input: &DepositInput<'_>,
    displaced_threshold: f64,
) -> Result<Deposit, DepositError> {
    validate(input, displaced_threshold)?;
    let classes = Classes::new(input, displaced_threshold)?;
    let original_face_angle_deg = input.original_face_angle_deg;
    let cot_original = cot_deg(original_face_angle_deg);
    let top = input.base_level + input.height;
    let (pos, h) = (input.position, input.spacing);

    // The crest: the leftmost meshed free-boundary rock particle at the top level.
    let crest = crest(pos, top, 0.5 * h, |i| {
        !classes.debris[i] && classes.meshed[i] && input.boundary[i]
    })
    .map(|i| pos[i]);
    let crest_retreat = crest.map(|c| c[0] - (input.toe_x + input.height * cot_original));

    let (scree, y_low, y_high) = classes.scree(crest)?;
    let scree_top = y_high - input.base_level;
    let scree_bottom = y_low - input.base_level;
    let (face, face_exposed_points) =
        crest.map_or((None, 0), |crest| classes.free_face(crest, y_high));
    let rock_face = classes.rock_face(crest.map_or(top, |c| c[1]));
    let core = classes.core(y_high);
    let areas = classes.areas(cot_original);
    // The scree fit needs meshed debris, so the denominator is positive.
    let bulking = areas.meshed / areas.meshed_initial;

    // The Fisher-Lehmann reference.
    let toe = [input.toe_x, input.base_level];
    let fisher_lehmann = FisherLehmann::new(
        input.height,
        original_face_angle_deg,
        scree.angle_deg,
        bulking,
    );
    let core_distance_mean = fisher_lehmann
        .as_ref()
        .ok()
        .and_then(|m| core_distance(&core, toe, m, scree_top));
    let reference_crest_retreat = fisher_lehmann
        .as_ref()
        .ok()
        .map(|m| m.retreat(scree_top.clamp(0.0, m.height())));

    Ok(Deposit {
        debris: classes.debris,
        free_debris: areas.free_debris,
        scree,
        scree_top,
        scree_bottom,
        face,
        face_exposed_points,
        rock_face,
        crest,
        crest_retreat,
        bulking,
        debris_area: areas.debris,
        eroded_area: areas.eroded,
        eroded_depth: areas.eroded_depth,
        core,
        fisher_lehmann,
        core_distance_mean,
        core_distance_mean_over_h: core_distance_mean.map(|d| d / input.height),
        reference_crest_retreat,
        toe,
        height: input.height,
        original_face_angle_deg,
    })
}

/// The particles of a [`DepositInput`] sorted into debris and rock, meshed or free: what
/// the measures of [`analyse`] read.
struct Classes<'a> {
    input: &'a DepositInput<'a>,
    /// Displaced by more than the threshold.
    debris: Vec<bool>,
    /// In some triangle of the mesh.
    meshed: Vec<bool>,
}

/// The debris's areas and how deep the erosion reached.
struct DebrisAreas {
    /// Current area of the debris (m² per metre).
    debris: f64,
    /// Initial area of the debris (m² per metre).
    eroded: f64,
    /// Current and initial areas of the meshed debris.
    meshed: f64,
    meshed_initial: f64,
    /// Debris particles in no triangle.
    free_debris: usize,
    /// The greatest depth behind the original face of a debris particle's initial position.
    eroded_depth: f64,
}

impl<'a> Classes<'a> {
    /// Errors when no particle is debris, or every one is.
    fn new(input: &'a DepositInput<'a>, displaced_threshold: f64) -> Result<Self, DepositError> {
        let n = input.position.len();
        let debris: Vec<bool> = input
            .displacement
            .iter()
            .map(|d| d[0].hypot(d[1]) > displaced_threshold)
            .collect();
        let num_debris = debris.iter().filter(|&&d| d).count();
        if num_debris == 0 {
            return Err(DepositError::NoDebris {
                threshold: displaced_threshold,
            });
        }
        if num_debris == n {
            return Err(DepositError::NoUndisturbed {
                threshold: displaced_threshold,
            });
        }
        let mut meshed = vec![false; n];
        for t in input.triangles {
            for &i in t {
                meshed[i] = true;
            }
        }
        Ok(Self {
            input,
            debris,
            meshed,
        })
    }

    fn pos(&self) -> &'a [Point] {
        self.input.position
    }

    /// The bin of width h of `p`'s height above the base.
    fn y_bin(&self, p: Point) -> i64 {
        ((p[1] - self.input.base_level) / self.input.spacing).floor() as i64
    }

    /// The scree: the upper envelope of the meshed debris in x-bins (left of the crest, its
    /// bin's highest meshed particle within h), trimmed at both ends and fitted; with the
    /// envelope's highest y.
    fn scree(&self, crest: Option<Point>) -> Result<(LineFit, f64, f64), DepositError> {
        let (input, pos, h) = (self.input, self.pos(), self.input.spacing);
        let x_bin = |i: usize| ((pos[i][0] - input.toe_x) / h).floor() as i64;
        let higher = |i: usize, e: usize| pos[i][1] > pos[e][1];
        let meshed = || (0..pos.len()).filter(|&i| self.meshed[i]);
        let highest_meshed = extreme_per_bin(meshed(), x_bin, higher);
        let highest_boundary_debris = extreme_per_bin(
            meshed().filter(|&i| {
                self.debris[i] && input.boundary[i] && crest.is_none_or(|c| pos[i][0] < c[0])
            }),
            x_bin,
            higher,
        );
        let candidates: Vec<(i64, Point)> = highest_boundary_debris
            .iter()
            .filter(|&(b, &i)| pos[highest_meshed[b]][1] <= pos[i][1] + h)
            .map(|(&b, &i)| (b, pos[i]))
            .collect();
        let envelope = connected_run(&candidates, h, input.base_level);
        let Some((y_low, y_high)) = y_range(&envelope) else {
            return Err(DepositError::TooFewPoints {
                what: "scree",
                found: 0,
                needed: MIN_FIT_POINTS,
            });
        };
        let trim = TRIM_FRACTION * (y_high - y_low);
        let scree_points: Vec<Point> = envelope
            .iter()
            .copied()
            .filter(|p| p[1] >= y_low + trim && p[1] <= y_high - trim)
            .collect();
        let scree = fit_line(&scree_points, h).ok_or(DepositError::TooFewPoints {
            what: "scree",
            found: scree_points.len(),
            needed: MIN_FIT_POINTS,
        })?;
        Ok((scree, y_low, y_high))
    }

    /// The free face: the leftmost exposed rock boundary in y-bins (its bin's leftmost
    /// meshed particle within h), from the scree top `y_high` to the crest, trimmed and
    /// fitted; with the number of exposed points before the trim.
    fn free_face(&self, crest: Point, y_high: f64) -> (Option<LineFit>, usize) {
        let (pos, h) = (self.pos(), self.input.spacing);
        let between = || {
            (0..pos.len()).filter(|&i| self.meshed[i] && pos[i][1] > y_high && pos[i][1] < crest[1])
        };
        let bin = |i: usize| self.y_bin(pos[i]);
        let further_left = |i: usize, e: usize| pos[i][0] < pos[e][0];
        let leftmost_meshed = extreme_per_bin(between(), bin, further_left);
        let leftmost_face = extreme_per_bin(
            between().filter(|&i| !self.debris[i] && self.input.boundary[i]),
            bin,
            further_left,
        );
        let trim = TRIM_FRACTION * (crest[1] - y_high);
        let exposed: Vec<Point> = leftmost_face
            .iter()
            .filter(|&(b, &i)| pos[leftmost_meshed[b]][0] >= pos[i][0] - h)
            .map(|(_, &i)| pos[i])
            .collect();
        let points: Vec<Point> = exposed
            .iter()
            .copied()
            .filter(|p| p[1] >= y_high + trim && p[1] <= crest[1] - trim)
            .collect();
        (fit_line(&points, h), exposed.len())
    }

    /// The rock face: the leftmost meshed rock in y-bins over the upper half of the cliff,
    /// up to `high` (the crest, or the top level without one), trimmed and fitted.
    fn rock_face(&self, high: f64) -> Option<LineFit> {
        let pos = self.pos();
        let low = self.input.base_level + 0.5 * self.input.height;
        let leftmost = extreme_per_bin(
            (0..pos.len()).filter(|&i| {
                !self.debris[i] && self.meshed[i] && pos[i][1] >= low && pos[i][1] <= high
            }),
            |i| self.y_bin(pos[i]),
            |i, e| pos[i][0] < pos[e][0],
        );
        let trim = TRIM_FRACTION * (high - low);
        let points: Vec<Point> = leftmost
            .values()
            .map(|&i| pos[i])
            .filter(|p| p[1] >= low + trim && p[1] <= high - trim)
            .collect();
        fit_line(&points, self.input.spacing)
    }

    /// The core: in each y-bin below the scree top `y_high`, the leftmost rock particle that
    /// shares a triangle with debris; sorted by height.
    fn core(&self, y_high: f64) -> Vec<Point> {
        let pos = self.pos();
        let mut against_debris = vec![false; pos.len()];
        for t in self.input.triangles {
            if t.iter().any(|&i| self.debris[i]) {
                for &i in t {
                    against_debris[i] |= !self.debris[i];
                }
            }
        }
        let leftmost_rock = extreme_per_bin(
            (0..pos.len()).filter(|&i| against_debris[i] && pos[i][1] <= y_high),
            |i| self.y_bin(pos[i]),
            |i, e| pos[i][0] < pos[e][0],
        );
        let mut core: Vec<Point> = leftmost_rock.values().map(|&i| pos[i]).collect();
        core.sort_by(|a, b| a[1].total_cmp(&b[1]));
        core
    }

    /// The debris's areas, and the erosion depth behind the original face (whose cotangent
    /// is `cot_original`).
    fn areas(&self, cot_original: f64) -> DebrisAreas {
        let input = self.input;
        let mut a = DebrisAreas {
            debris: 0.0,
            eroded: 0.0,
            meshed: 0.0,
            meshed_initial: 0.0,
            free_debris: 0,
            eroded_depth: f64::NEG_INFINITY,
        };
        for i in (0..self.debris.len()).filter(|&i| self.debris[i]) {
            a.debris += input.area[i];
            a.eroded += input.initial_area[i];
            if self.meshed[i] {
                a.meshed += input.area[i];
                a.meshed_initial += input.initial_area[i];
            } else {
                a.free_debris += 1;
            }
            let p0 = input.initial_position[i];
            let face_x = input.toe_x + (p0[1] - input.base_level) * cot_original;
            a.eroded_depth = a.eroded_depth.max(p0[0] - face_x);
        }
        a
    }
}

/// The scree's part of an upper envelope given as `(x-bin, point)` in bin order: of the runs
/// the envelope is cut into, the one with the most points among those that reach down to
/// within [`RUN_BASE_SPACINGS`] spacings of the base (`base_level`); empty when none does.
/// The envelope is cut where it breaks, that is where the next
/// point lies more than [`RUN_BIN_GAP`] bins further on or rises or falls by more than
/// `RUN_RISE_SPACINGS · h + RUN_RISE_SLOPE · |Δx|` (steeper than any scree stands: debris
/// left on the lip above a vertical face is cut off from the scree below it); the first of
/// equal runs.
fn connected_run(envelope: &[(i64, Point)], h: f64, base_level: f64) -> Vec<Point> {
    let on_base = |run: &[(i64, Point)]| {
        let low = run.iter().map(|&(_, p)| p[1]).fold(f64::INFINITY, f64::min);
        low - base_level <= RUN_BASE_SPACINGS * h
    };
    let mut best: &[(i64, Point)] = &[];
    let mut start = 0;
    for k in 1..=envelope.len() {
        let breaks = k == envelope.len() || {
            let ((b0, p0), (b1, p1)) = (envelope[k - 1], envelope[k]);
            b1 - b0 > RUN_BIN_GAP
                || (p1[1] - p0[1]).abs()
                    > RUN_RISE_SPACINGS * h + RUN_RISE_SLOPE * (p1[0] - p0[0]).abs()
        };
        if breaks {
            let run = &envelope[start..k];
            if on_base(run) && run.len() > best.len() {
                best = run;
            }
            start = k;
        }
    }
    best.iter().map(|&(_, p)| p).collect()
}

/// In each bin of `indices`, the index that beats the others (`better(i, e)`: `i` replaces
/// the bin's current `e`); the first of equals stays.
fn extreme_per_bin(
    indices: impl Iterator<Item = usize>,
    bin: impl Fn(usize) -> i64,
    better: impl Fn(usize, usize) -> bool,
) -> BTreeMap<i64, usize> {
    let mut out: BTreeMap<i64, usize> = BTreeMap::new();
    for i in indices {
        let e = out.entry(bin(i)).or_insert(i);
        if better(i, *e) {
            *e = i;
        }
    }
    out
}

/// The mean distance (m) of `core` (absolute coordinates) to the core of `model` up to the
/// scree-top height `scree_top` (clamped to [0, H]), the model's origin at `toe`.
fn core_distance(core: &[Point], toe: Point, model: &FisherLehmann, scree_top: f64) -> Option<f64> {
    if core.is_empty() {
        return None;
    }
    let y = scree_top.clamp(0.0, model.height());
    let sum: f64 = core
        .iter()
        .map(|p| model.distance_to_core_up_to([p[0] - toe[0], p[1] - toe[1]], y))
        .sum();
    Some(sum / core.len() as f64)
}

/// The lowest and highest y of `points`, `None` if empty.
fn y_range(points: &[Point]) -> Option<(f64, f64)> {
    let lo = points.iter().map(|p| p[1]).min_by(f64::total_cmp)?;
    let hi = points.iter().map(|p| p[1]).max_by(f64::total_cmp)?;
    Some((lo, hi))
}

/// Orthogonal least squares through `points`, then one re-fit without the points farther
/// from the line than max(3 × 1.4826 × the median distance, h/2). `None` with fewer than
/// [`MIN_FIT_POINTS`] points.
fn fit_line(points: &[Point], h: f64) -> Option<LineFit> {
    let first = principal_line(points)?;
    let mut distances: Vec<f64> = points.iter().map(|&p| first.distance(p)).collect();
    let residuals = distances.clone();
    distances.sort_by(f64::total_cmp);
    let median = distances[distances.len() / 2];
    let limit = (3.0 * 1.4826 * median).max(0.5 * h);
    let inliers: Vec<Point> = points
        .iter()
        .zip(&residuals)
        .filter(|&(_, &r)| r <= limit)
        .map(|(&p, _)| p)
        .collect();
    let (line, points, outliers) = match principal_line(&inliers) {
        Some(line) if inliers.len() < points.len() => {
            let dropped = points.len() - inliers.len();
            (line, inliers, dropped)
        }
        _ => (first, points.to_vec(), 0),
    };
    let rms = (points
        .iter()
        .map(|&p| line.distance(p).powi(2))
        .sum::<f64>()
        / points.len() as f64)
        .sqrt();
    Some(LineFit {
        angle_deg: line.direction[1].atan2(line.direction[0]).to_degrees(),
        rms,
        centroid: line.centroid,
        points,
        outliers,
    })
}

/// A line through a centroid with a unit direction pointing upwards (dy ≥ 0).
struct Line {
    centroid: Point,
    direction: [f64; 2],
}

impl Line {
    fn distance(&self, p: Point) -> f64 {
        let (dx, dy) = (p[0] - self.centroid[0], p[1] - self.centroid[1]);
        (dx * self.direction[1] - dy * self.direction[0]).abs()
    }
}

/// The principal axis of `points`; `None` with fewer than [`MIN_FIT_POINTS`].
fn principal_line(points: &[Point]) -> Option<Line> {
    if points.len() < MIN_FIT_POINTS {
        return None;
    }
    let m = points.len() as f64;
    let cx = points.iter().map(|p| p[0]).sum::<f64>() / m;
    let cy = points.iter().map(|p| p[1]).sum::<f64>() / m;
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for p in points {
        let (dx, dy) = (p[0] - cx, p[1] - cy);
        sxx += dx * dx;
        syy += dy * dy;
        sxy += dx * dy;
    }
    let theta = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    let (mut s, mut c) = theta.sin_cos();
    if s < 0.0 {
        (s, c) = (-s, -c);
    }
    Some(Line {
        centroid: [cx, cy],
        direction: [c, s],
    })
}

/// cot of an angle in degrees, exactly 0 at 90°.
fn cot_deg(deg: f64) -> f64 {
    if deg == 90.0 {
        0.0
    } else {
        1.0 / deg.to_radians().tan()
    }
}

fn validate(input: &DepositInput<'_>, threshold: f64) -> Result<(), DepositError> {
    let n = input.position.len();
    for (name, got) in [
        ("initial_position", input.initial_position.len()),
        ("displacement", input.displacement.len()),
        ("area", input.area.len()),
        ("initial_area", input.initial_area.len()),
        ("boundary", input.boundary.len()),
    ] {
        if got != n {
            return Err(DepositError::LengthMismatch {
                name,
                expected: n,
                got,
            });
        }
    }
    let parameter = |name, value: f64, ok: bool, expected| {
        if ok {
            Ok(())
        } else {
            Err(DepositError::InvalidParameter {
                name,
                value,
                expected,
            })
        }
    };
    let h = input.height;
    parameter("height", h, h.is_finite() && h > 0.0, "finite and > 0 (m)")?;
    let s = input.spacing;
    parameter("spacing", s, s.is_finite() && s > 0.0, "finite and > 0 (m)")?;
    parameter(
        "base_level",
        input.base_level,
        input.base_level.is_finite(),
        "finite (m)",
    )?;
    parameter("toe_x", input.toe_x, input.toe_x.is_finite(), "finite (m)")?;
    let beta = input.original_face_angle_deg;
    parameter(
        "original_face_angle_deg",
        beta,
        beta > 0.0 && beta <= 90.0,
        "in (0, 90] degrees",
    )?;
    parameter(
        "displaced_threshold",
        threshold,
        threshold.is_finite() && threshold >= 0.0,
        "finite and ≥ 0 (m)",
    )?;
    let value = |name, index, value: f64, ok: bool, expected| {
        if ok {
            Ok(())
        } else {
            Err(DepositError::InvalidValue {
                name,
                index,
                value,
                expected,
            })
        }
    };
    for (name, points) in [
        ("position", input.position),
        ("initial_position", input.initial_position),
        ("displacement", input.displacement),
    ] {
        for (i, p) in points.iter().enumerate() {
            for c in p {
                value(name, i, *c, c.is_finite(), "finite")?;
            }
        }
    }
    for (i, &a) in input.area.iter().enumerate() {
        value(
            "area",
            i,
            a,
            a.is_finite() && a >= 0.0,
            "finite and ≥ 0 (m²)",
        )?;
    }
    for (i, &a) in input.initial_area.iter().enumerate() {
        value(
            "initial_area",
            i,
            a,
            a.is_finite() && a > 0.0,
            "finite and > 0 (m²)",
        )?;
    }
    for (triangle, t) in input.triangles.iter().enumerate() {
        if let Some(&index) = t.iter().find(|&&i| i >= n) {
            return Err(DepositError::TriangleIndex {
                triangle,
                index,
                num_particles: n,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_angles_cover_the_half_turn() {
        let line = |dir: [f64; 2]| -> Vec<Point> {
            (0..5)
                .map(|i| [2.0 + dir[0] * i as f64, 1.0 + dir[1] * i as f64])
                .collect()
        };
        for (deg, expected) in [(30.0f64, 30.0), (90.0, 90.0), (100.0, 100.0), (0.0, 0.0)] {
            let t = deg.to_radians();
            let fit = fit_line(&line([t.cos(), t.sin()]), 1.0).unwrap();
            assert!((fit.angle_deg - expected).abs() < 1e-9, "{deg}: {fit:?}");
            assert!(fit.rms < 1e-12);
            // Reversed direction: the same upward angle.
            let fit = fit_line(&line([-t.cos(), -t.sin()]), 1.0).unwrap();
            assert!(
                (fit.angle_deg - expected).abs() < 1e-9,
                "{deg} reversed: {fit:?}"
            );
        }
        assert!(fit_line(&[[0.0, 0.0], [1.0, 1.0]], 1.0).is_none());
    }

    #[test]
    fn an_outlier_is_dropped_and_refitted() {
        let mut points: Vec<Point> = (0..20).map(|i| [i as f64, 0.5 * i as f64]).collect();
        points.push([10.0, 20.0]);
        let fit = fit_line(&points, 1.0).unwrap();
        assert_eq!(fit.outliers, 1);
        assert_eq!(fit.points.len(), 20);
        assert!((fit.angle_deg - 0.5f64.atan().to_degrees()).abs() < 1e-9);
    }
}
