//! The quantities a snapshot reads and the map from each to the file's array that holds it.

use std::collections::BTreeMap;

use super::SnapshotError;

/// A quantity a [`FieldMap`] can name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Quantity {
    /// Position, first axis (PySPH's `x`; a VTK file's positions are its points).
    X,
    /// Position, second axis.
    Y,
    /// Position, third axis.
    Z,
    /// Mass.
    Mass,
    /// Density.
    Density,
    /// Pressure p (σ = −p + tr(S)/d).
    Pressure,
    /// Isotropic stress, positive in tension (taken as σ where present).
    Stress,
    /// Smoothing length.
    H,
    /// Deviatoric stress component S₀₀.
    S00,
    /// S₀₁.
    S01,
    /// S₀₂.
    S02,
    /// S₁₁.
    S11,
    /// S₁₂.
    S12,
    /// S₂₂.
    S22,
}

impl Quantity {
    /// Every quantity, in the order of the docs.
    pub const ALL: [Quantity; 14] = [
        Quantity::X,
        Quantity::Y,
        Quantity::Z,
        Quantity::Mass,
        Quantity::Density,
        Quantity::Pressure,
        Quantity::Stress,
        Quantity::H,
        Quantity::S00,
        Quantity::S01,
        Quantity::S02,
        Quantity::S11,
        Quantity::S12,
        Quantity::S22,
    ];

    /// The six deviatoric components.
    pub const DEVIATORIC: [Quantity; 6] = [
        Quantity::S00,
        Quantity::S01,
        Quantity::S02,
        Quantity::S11,
        Quantity::S12,
        Quantity::S22,
    ];

    /// Its name in a field spec (`mass`, `density`, …).
    pub fn name(self) -> &'static str {
        match self {
            Quantity::X => "x",
            Quantity::Y => "y",
            Quantity::Z => "z",
            Quantity::Mass => "mass",
            Quantity::Density => "density",
            Quantity::Pressure => "pressure",
            Quantity::Stress => "stress",
            Quantity::H => "h",
            Quantity::S00 => "s00",
            Quantity::S01 => "s01",
            Quantity::S02 => "s02",
            Quantity::S11 => "s11",
            Quantity::S12 => "s12",
            Quantity::S22 => "s22",
        }
    }

    /// The quantity of a field spec's name.
    pub fn from_name(name: &str) -> Option<Quantity> {
        Quantity::ALL.into_iter().find(|q| q.name() == name)
    }

    /// The arrays tried, in order, where the field map names none: sphstab's own names first,
    /// then PySPH's (`m`, `rho`, `p`) and DualSPHysics' (`Mass`, `Rhop`, `Press`).
    pub fn defaults(self) -> &'static [&'static str] {
        match self {
            Quantity::X => &["x"],
            Quantity::Y => &["y"],
            Quantity::Z => &["z"],
            Quantity::Mass => &["mass", "m", "Mass"],
            Quantity::Density => &["density", "rho", "Rhop", "Rho"],
            Quantity::Pressure => &["p", "pressure", "Press", "Pressure"],
            Quantity::Stress => &["stress"],
            Quantity::H => &["h"],
            Quantity::S00 => &["s00"],
            Quantity::S01 => &["s01"],
            Quantity::S02 => &["s02"],
            Quantity::S11 => &["s11"],
            Quantity::S12 => &["s12"],
            Quantity::S22 => &["s22"],
        }
    }

    /// Whether its values must be > 0 (mass, density, h).
    pub fn positive(self) -> bool {
        matches!(self, Quantity::Mass | Quantity::Density | Quantity::H)
    }

    /// The tensor indices (a, b), a ≤ b, of a deviatoric component.
    pub fn component(self) -> Option<(usize, usize)> {
        match self {
            Quantity::S00 => Some((0, 0)),
            Quantity::S01 => Some((0, 1)),
            Quantity::S02 => Some((0, 2)),
            Quantity::S11 => Some((1, 1)),
            Quantity::S12 => Some((1, 2)),
            Quantity::S22 => Some((2, 2)),
            Quantity::X
            | Quantity::Y
            | Quantity::Z
            | Quantity::Mass
            | Quantity::Density
            | Quantity::Pressure
            | Quantity::Stress
            | Quantity::H => None,
        }
    }
}

/// Which array of the file holds each quantity: `quantity=ARRAY` pairs, e.g. parsed from
/// `--field mass=Mass --field density=Rhop`. A quantity it does not name is looked for under
/// its defaults ([`Quantity::defaults`]).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FieldMap {
    map: BTreeMap<Quantity, String>,
}

impl FieldMap {
    /// The empty map: every quantity under its defaults.
    pub fn new() -> FieldMap {
        FieldMap::default()
    }

    /// The map of `QUANTITY=ARRAY` specs; refuses a spec without `=`, an unknown quantity, an
    /// empty array name and a quantity named twice.
    pub fn parse(specs: &[String]) -> Result<FieldMap, SnapshotError> {
        let mut map = FieldMap::new();
        for spec in specs {
            let bad = |message: &str| SnapshotError::FieldSpec {
                spec: spec.clone(),
                message: message.into(),
            };
            let (q, array) = spec
                .split_once('=')
                .ok_or_else(|| bad("expected QUANTITY=ARRAY"))?;
            let (q, array) = (q.trim(), array.trim());
            let quantity = Quantity::from_name(q).ok_or_else(|| {
                bad(&format!(
                    "unknown quantity `{q}` (expected one of {})",
                    Quantity::ALL.map(Quantity::name).join(", ")
                ))
            })?;
            if array.is_empty() {
                return Err(bad("the array name is empty"));
            }
            if map.map.contains_key(&quantity) {
                return Err(bad(&format!("`{q}` is named twice")));
            }
            map.map.insert(quantity, array.to_string());
        }
        Ok(map)
    }

    /// Names `array` as the one holding `quantity` (replacing any earlier name).
    pub fn insert(&mut self, quantity: Quantity, array: impl Into<String>) {
        self.map.insert(quantity, array.into());
    }

    /// The array the map names for `quantity`.
    pub fn get(&self, quantity: Quantity) -> Option<&str> {
        self.map.get(&quantity).map(String::as_str)
    }

    /// The named quantities and their arrays.
    pub fn iter(&self) -> impl Iterator<Item = (Quantity, &str)> {
        self.map.iter().map(|(q, a)| (*q, a.as_str()))
    }

    /// Whether it names nothing.
    pub fn is_empty(&self) -> bool {
        self.map.is_empty()
    }
}
