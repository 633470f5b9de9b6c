//! From a validated scene to a ready simulation.

use talus_pfem::geometry::{
    ParticleCloud, Polygon, coincident_sites, distance_to_polyline, fill_polygons,
};
use talus_pfem::{Particles, PfemError, RigidBoundary, Simulation};

use super::{Scene, SceneError};

/// Two particles of different bodies closer than this fraction of their spacing are one
/// site (an edge the bodies share).
const COINCIDENT_FRACTION: f64 = 1e-6;

pub(super) fn build(scene: &Scene) -> Result<Simulation, SceneError> {
    // Phase 1: everything is checked before anything is built.
    scene.validate()?;
    let materials = scene
        .materials
        .iter()
        .enumerate()
        .map(|(i, m)| m.params(&format!("materials[{i}]")))
        .collect::<Result<Vec<_>, _>>()?;
    let body_material: Vec<usize> = scene
        .bodies
        .iter()
        .map(|b| {
            scene
                .material_index(&b.material)
                .expect("validated: every body's material exists")
        })
        .collect();
    let params = scene.simulation_params()?;
    let effects = scene.resolved_effects();
    let boundaries = scene
        .resolved_boundaries()
        .iter()
        .map(|b| RigidBoundary::new(&b.name, b.vertices.clone(), b.contact.into()))
        .collect::<Result<Vec<_>, _>>()
        .map_err(SceneError::from_pfem_input)?;

    // Phase 2: the particles, body by body, without the sites bodies share.
    let (cloud, site) = filled(scene)?;
    let mut index = vec![usize::MAX; cloud.len()];
    let mut positions = Vec::with_capacity(cloud.len());
    let mut h = Vec::with_capacity(cloud.len());
    let mut material = Vec::with_capacity(cloud.len());
    let mut cohesion = Vec::with_capacity(cloud.len());
    for k in (0..cloud.len()).filter(|&k| site[k] == k) {
        index[k] = positions.len();
        let m = body_material[cloud.body[k]];
        positions.push(cloud.points[k]);
        h.push(cloud.spacing[k]);
        material.push(m);
        cohesion.push(materials[m].mohr_coulomb().map_or(0.0, |mc| mc.cohesion()));
    }
    let mut particles =
        Particles::new(positions, h, material, cohesion).map_err(SceneError::from_pfem_input)?;
    // The bodies' outlines, for the first mesh; an edge two bodies share is interior.
    let mut edges: Vec<[usize; 2]> = cloud
        .boundary_edges
        .iter()
        .map(|e| e.map(|k| index[site[k]]))
        .filter(|e| e[0] != e[1])
        .collect();
    let mut sorted = edges.clone();
    sorted.sort_unstable();
    edges.retain(|&[a, b]| sorted.binary_search(&[b, a]).is_err());

    // Phase 3: the supports.
    apply_supports(scene, &particles.position, &particles.spacing, |k, fix| {
        for d in 0..2 {
            particles.fixed[k][d] |= fix[d];
        }
    })?;

    // Phase 4: the simulation (meshing, cells, masses).
    Simulation::with_known_boundary(particles, materials, boundaries, effects, params, &edges)
        .map_err(|e| match e {
            e @ PfemError::InvalidInput { .. } => SceneError::from_pfem_input(e),
            other => SceneError::Build(other),
        })
}

/// The bodies filled with particles, and the site of each particle: itself, or for a
/// particle of a later body that coincides with one of an earlier body, that one.
fn filled(scene: &Scene) -> Result<(ParticleCloud, Vec<usize>), SceneError> {
    let polygons = scene
        .bodies
        .iter()
        .enumerate()
        .map(|(i, b)| {
            Polygon::new(b.polygon.clone())
                .map_err(|e| SceneError::invalid(format!("bodies[{i}].polygon"), e.to_string()))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let spacing: Vec<f64> = scene.bodies.iter().map(|b| b.spacing).collect();
    let cloud = fill_polygons(&polygons, &spacing)
        .map_err(|e| SceneError::invalid("bodies", e.to_string()))?;
    let site = coincident_sites(
        &cloud.points,
        &cloud.body,
        &cloud.spacing,
        COINCIDENT_FRACTION,
    );
    Ok((cloud, site))
}

/// The particles of a validated scene, in all and body by body, as [`build`] creates them
/// (bodies filled, shared sites once), with the supports checked: linear in the particles,
/// without the mesh.
pub(super) fn count_particles(scene: &Scene) -> Result<(usize, Vec<usize>), SceneError> {
    let (cloud, site) = filled(scene)?;
    let mut per_body = vec![0; scene.bodies.len()];
    let mut position = Vec::new();
    let mut spacing = Vec::new();
    for k in (0..cloud.len()).filter(|&k| site[k] == k) {
        per_body[cloud.body[k]] += 1;
        position.push(cloud.points[k]);
        spacing.push(cloud.spacing[k]);
    }
    apply_supports(scene, &position, &spacing, |_, _| {})?;
    Ok((position.len(), per_body))
}

/// Calls `fix(k, components)` for each particle a support fixes; an error names a support
/// that fixes none.
fn apply_supports(
    scene: &Scene,
    position: &[[f64; 2]],
    spacing: &[f64],
    mut fix: impl FnMut(usize, [bool; 2]),
) -> Result<(), SceneError> {
    for (i, support) in scene.supports.iter().enumerate() {
        let components = support.fix.components();
        let mut fixed = 0;
        for k in 0..position.len() {
            let tolerance = support.tolerance.unwrap_or(0.25 * spacing[k]);
            if distance_to_polyline(position[k], &support.vertices) <= tolerance {
                fix(k, components);
                fixed += 1;
            }
        }
        if fixed == 0 {
            let tolerance = match support.tolerance {
                Some(t) => format!("{t} m"),
                None => "a quarter of the particle spacing".to_owned(),
            };
            return Err(SceneError::invalid(
                format!("supports[{i}].vertices"),
                format!("fixes no particle: none lies within {tolerance} of the polyline"),
            ));
        }
    }
    Ok(())
}
