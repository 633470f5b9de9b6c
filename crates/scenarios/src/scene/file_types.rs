//! The scene file's own spelling of the engine's options: each type here is what a scene
//! file writes, mapped onto the talus-pfem or talus-conic type it stands for, so that
//! renaming or extending an engine type cannot change the file format.

use serde::{Deserialize, Serialize};
use talus_pfem::conic;

/// A field-less file enum, its spelling, and its mapping onto (and back from) the engine's.
macro_rules! file_enum {
    (
        $(#[$meta:meta])*
        $name:ident => $engine:ty, $spelling:literal {
            $($(#[$vmeta:meta])* $variant:ident),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
        #[serde(rename_all = $spelling)]
        pub enum $name {
            $($(#[$vmeta])* $variant),+
        }

        impl From<$name> for $engine {
            fn from(value: $name) -> Self {
                match value {
                    $($name::$variant => <$engine>::$variant),+
                }
            }
        }
    };
}

file_enum! {
    /// `[effects] inertia`: [`talus_pfem::Inertia`].
    Inertia => talus_pfem::Inertia, "kebab-case" {
        /// `"dynamic"`.
        Dynamic,
        /// `"quasi-static"`.
        QuasiStatic,
    }
}

file_enum! {
    /// `[debris] resurface`: [`talus_pfem::recession::Resurface`].
    #[derive(Default)]
    Resurface => talus_pfem::recession::Resurface, "kebab-case" {
        /// `"keep"`, the default.
        #[default]
        Keep,
        /// `"reseed"`.
        Reseed,
    }
}

file_enum! {
    /// `[solver] non_associated`: [`talus_pfem::NonAssociated`].
    NonAssociated => talus_pfem::NonAssociated, "kebab-case" {
        /// `"davis"`.
        Davis,
        /// `"fixed-pressure"`.
        FixedPressure,
        /// `"lagged-pressure"`.
        LaggedPressure,
    }
}

file_enum! {
    /// `[solver] kkt`: [`conic::KktSolver`].
    KktSolver => conic::KktSolver, "lowercase" {
        /// `"qdldl"`.
        Qdldl,
        /// `"faer"`.
        Faer,
    }
}

file_enum! {
    /// `[solver] backend`: [`conic::Backend`].
    Backend => conic::Backend, "lowercase" {
        /// `"clarabel"`.
        Clarabel,
        /// `"structured"`.
        Structured,
    }
}

file_enum! {
    /// `[solver] ordering`: [`conic::SolveOrdering`].
    SolveOrdering => conic::SolveOrdering, "snake_case" {
        /// `"amd"`.
        Amd,
        /// `"nested_dissection"`.
        NestedDissection,
    }
}

/// `[effects] remeshing`: [`talus_pfem::Remeshing`]. `"never"`, `"every-step"`,
/// `{ every = n }` or `"when-moved"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Remeshing {
    /// `"never"`.
    Never,
    /// `"every-step"`.
    EveryStep,
    /// `{ every = n }`.
    Every(u32),
    /// `"when-moved"`.
    WhenMoved,
}

impl From<Remeshing> for talus_pfem::Remeshing {
    fn from(value: Remeshing) -> Self {
        match value {
            Remeshing::Never => Self::Never,
            Remeshing::EveryStep => Self::EveryStep,
            Remeshing::Every(n) => Self::Every(n),
            Remeshing::WhenMoved => Self::WhenMoved,
        }
    }
}

/// A boundary's `contact`: [`talus_pfem::ContactLaw`], e.g.
/// `{ law = "cohesive-frictional", friction_deg = 20.0, cohesion = 1.0e3 }`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ContactLaw {
    /// `"frictionless"`.
    Frictionless,
    /// `"frictional"` with `friction_deg`.
    Frictional {
        /// The interface friction angle (degrees).
        friction_deg: f64,
    },
    /// `"cohesive-frictional"` with `friction_deg` and `cohesion`.
    CohesiveFrictional {
        /// The interface friction angle (degrees).
        friction_deg: f64,
        /// The interface cohesion (Pa).
        cohesion: f64,
    },
    /// `"rough"`.
    Rough,
}

impl From<ContactLaw> for talus_pfem::ContactLaw {
    fn from(value: ContactLaw) -> Self {
        match value {
            ContactLaw::Frictionless => Self::Frictionless,
            ContactLaw::Frictional { friction_deg } => Self::Frictional { friction_deg },
            ContactLaw::CohesiveFrictional {
                friction_deg,
                cohesion,
            } => Self::CohesiveFrictional {
                friction_deg,
                cohesion,
            },
            ContactLaw::Rough => Self::Rough,
        }
    }
}

/// `[effects.region]`: [`talus_pfem::RegionParams`], each field optional with the engine's
/// default.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RegionParams {
    /// A particle moves when its speed exceeds this (m/s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed: Option<f64>,
    /// Steps a particle stays in the region after it last moved.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub linger: Option<u32>,
    /// Rings of mesh neighbours added around the region's seeds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rings: Option<u32>,
    /// The fraction of the Mohr-Coulomb radius above which a particle is near yield.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub yield_ratio: Option<f64>,
    /// The fraction of its weight above which a held particle is out of balance.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub balance_tolerance: Option<f64>,
    /// The whole program is solved every this many dynamic steps.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub whole_every: Option<u32>,
    /// The most re-solves of one sub-step with a grown region.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_resolves: Option<u32>,
    /// How the particles outside the region move: `"rest"` or `"predicted"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hold: Option<talus_pfem::Hold>,
    /// With `hold = "predicted"`, the change of velocity in a step, as a fraction of g Δt,
    /// above which a particle moves.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub acceleration: Option<f64>,
}

impl From<RegionParams> for talus_pfem::RegionParams {
    fn from(value: RegionParams) -> Self {
        let d = Self::default();
        Self {
            speed: value.speed.unwrap_or(d.speed),
            linger: value.linger.unwrap_or(d.linger),
            rings: value.rings.unwrap_or(d.rings),
            yield_ratio: value.yield_ratio.unwrap_or(d.yield_ratio),
            balance_tolerance: value.balance_tolerance.unwrap_or(d.balance_tolerance),
            whole_every: value.whole_every.unwrap_or(d.whole_every),
            max_resolves: value.max_resolves.unwrap_or(d.max_resolves),
            hold: value.hold.unwrap_or(d.hold),
            acceleration: value.acceleration.unwrap_or(d.acceleration),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One value of each file type, as a scene file writes it.
    #[derive(Deserialize)]
    struct Spellings {
        inertia: Inertia,
        resurface: Resurface,
        non_associated: NonAssociated,
        kkt: KktSolver,
        backend: Backend,
        ordering: SolveOrdering,
        remeshing: Remeshing,
        every: Remeshing,
        contact: ContactLaw,
        region: RegionParams,
    }

    /// The file's spellings map onto the engine's values, whatever the engine calls them.
    #[test]
    fn the_file_spellings_map_onto_the_engine() {
        let s: Spellings = toml::from_str(
            r#"
            inertia = "quasi-static"
            resurface = "reseed"
            non_associated = "lagged-pressure"
            kkt = "qdldl"
            backend = "structured"
            ordering = "nested_dissection"
            remeshing = "when-moved"
            every = { every = 3 }
            contact = { law = "cohesive-frictional", friction_deg = 20.0, cohesion = 1.0e3 }
            region = { rings = 4 }
            "#,
        )
        .unwrap();
        assert_eq!(
            talus_pfem::Inertia::from(s.inertia),
            talus_pfem::Inertia::QuasiStatic
        );
        assert_eq!(
            talus_pfem::recession::Resurface::from(s.resurface),
            talus_pfem::recession::Resurface::Reseed
        );
        assert_eq!(
            talus_pfem::NonAssociated::from(s.non_associated),
            talus_pfem::NonAssociated::LaggedPressure
        );
        assert_eq!(conic::KktSolver::from(s.kkt), conic::KktSolver::Qdldl);
        assert_eq!(conic::Backend::from(s.backend), conic::Backend::Structured);
        assert_eq!(
            conic::SolveOrdering::from(s.ordering),
            conic::SolveOrdering::NestedDissection
        );
        assert_eq!(
            talus_pfem::Remeshing::from(s.remeshing),
            talus_pfem::Remeshing::WhenMoved
        );
        assert_eq!(
            talus_pfem::Remeshing::from(s.every),
            talus_pfem::Remeshing::Every(3)
        );
        assert_eq!(
            talus_pfem::ContactLaw::from(s.contact),
            talus_pfem::ContactLaw::CohesiveFrictional {
                friction_deg: 20.0,
                cohesion: 1.0e3
            }
        );
        let region = talus_pfem::RegionParams::from(s.region);
        assert_eq!(
            region,
            talus_pfem::RegionParams {
                rings: 4,
                ..talus_pfem::RegionParams::default()
            }
        );
        assert_eq!(Resurface::default(), Resurface::Keep);
    }
}
