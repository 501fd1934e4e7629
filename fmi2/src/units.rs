//! SI units of the skytop FMUs, with the US display units of the 1963
//! report (ft, lbf, slug) declared as FMI 2.0 DisplayUnits.
//!
//! FMI 2.0: `value_DisplayUnit = factor * value_Unit + offset`, so a display
//! factor is the reciprocal of the size of the display unit in SI.

/// Exponents of the SI base units (kg, m, s, A, K, mol, cd, rad) and the
/// base-unit factor, as in the FMI 2.0 `BaseUnit` element.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct BaseUnit {
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    pub a: i32,
    pub rad: i32,
}

/// A display unit: its name and its size in the SI unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisplayUnit {
    pub name: &'static str,
    /// How many SI units one display unit is (1 ft = 0.3048 m).
    pub size: f64,
}

impl DisplayUnit {
    /// The FMI `factor` attribute: display = factor * SI.
    pub fn factor(&self) -> f64 {
        1.0 / self.size
    }
}

/// One `Unit` element.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    pub name: &'static str,
    pub base: BaseUnit,
    pub display: &'static [DisplayUnit],
}

/// 1 ft in m.
pub const FT: f64 = 0.3048;
/// 1 lbf in N.
pub const LBF: f64 = 4.448_221_615_260_5;
/// 1 slug in kg (1 lbf·s²/ft).
pub const SLUG: f64 = LBF / FT;
/// Standard gravity, m/s².
pub const G0: f64 = 9.806_65;

const fn b(kg: i32, m: i32, s: i32, a: i32, rad: i32) -> BaseUnit {
    BaseUnit { kg, m, s, a, rad }
}

const fn d(name: &'static str, size: f64) -> DisplayUnit {
    DisplayUnit { name, size }
}

/// Every unit a skytop variable may name.
pub const UNITS: &[Unit] = &[
    Unit {
        name: "m",
        base: b(0, 1, 0, 0, 0),
        display: &[d("ft", FT), d("in", 0.0254), d("mm", 1e-3)],
    },
    Unit {
        name: "m/s",
        base: b(0, 1, -1, 0, 0),
        display: &[d("ft/s", FT)],
    },
    Unit {
        name: "m/s2",
        base: b(0, 1, -2, 0, 0),
        display: &[d("ft/s2", FT), d("g", G0)],
    },
    Unit {
        name: "kg",
        base: b(1, 0, 0, 0, 0),
        display: &[d("slug", SLUG), d("lbm", 0.453_592_37)],
    },
    Unit {
        name: "kg/s",
        base: b(1, 0, -1, 0, 0),
        display: &[d("slug/s", SLUG), d("lbm/s", 0.453_592_37)],
    },
    Unit {
        name: "kg.m",
        base: b(1, 1, 0, 0, 0),
        display: &[d("slug.ft", SLUG * FT)],
    },
    Unit {
        name: "kg.m2",
        base: b(1, 2, 0, 0, 0),
        display: &[d("slug.ft2", SLUG * FT * FT)],
    },
    Unit {
        name: "kg/m",
        base: b(1, -1, 0, 0, 0),
        display: &[d("lbm/ft", 0.453_592_37 / FT)],
    },
    Unit {
        name: "N",
        base: b(1, 1, -2, 0, 0),
        display: &[d("lbf", LBF)],
    },
    Unit {
        name: "N.s",
        base: b(1, 1, -1, 0, 0),
        display: &[d("lbf.s", LBF)],
    },
    Unit {
        name: "N/m",
        base: b(1, 0, -2, 0, 0),
        display: &[d("lbf/ft", LBF / FT)],
    },
    Unit {
        name: "N.s/m",
        base: b(1, 0, -1, 0, 0),
        display: &[d("lbf.s/ft", LBF / FT)],
    },
    Unit {
        name: "N.m",
        base: b(1, 2, -2, 0, 0),
        display: &[d("lbf.ft", LBF * FT)],
    },
    Unit {
        name: "N.m/rad",
        base: b(1, 2, -2, 0, -1),
        display: &[d("lbf.ft/rad", LBF * FT)],
    },
    Unit {
        name: "N.m.s/rad",
        base: b(1, 2, -1, 0, -1),
        display: &[d("lbf.ft.s/rad", LBF * FT)],
    },
    Unit {
        name: "Pa",
        base: b(1, -1, -2, 0, 0),
        display: &[d("psi", LBF / (0.0254 * 0.0254))],
    },
    Unit {
        name: "s",
        base: b(0, 0, 1, 0, 0),
        display: &[d("ms", 1e-3)],
    },
    Unit {
        name: "1/s",
        base: b(0, 0, -1, 0, 0),
        display: &[],
    },
    Unit {
        name: "Hz",
        base: b(0, 0, -1, 0, 0),
        display: &[],
    },
    Unit {
        name: "rad",
        base: b(0, 0, 0, 0, 1),
        display: &[d("deg", std::f64::consts::PI / 180.0)],
    },
    Unit {
        name: "rad/m",
        base: b(0, -1, 0, 0, 1),
        display: &[d("rad/ft", 1.0 / FT)],
    },
    Unit {
        name: "rad/s",
        base: b(0, 0, -1, 0, 1),
        display: &[
            d("rpm", std::f64::consts::PI / 30.0),
            d("cps", 2.0 * std::f64::consts::PI),
        ],
    },
    Unit {
        name: "rad/s2",
        base: b(0, 0, -2, 0, 1),
        display: &[],
    },
    Unit {
        name: "A",
        base: b(0, 0, 0, 1, 0),
        display: &[d("mA", 1e-3)],
    },
    Unit {
        name: "V",
        base: b(1, 2, -3, -1, 0),
        display: &[],
    },
    Unit {
        name: "Ohm",
        base: b(1, 2, -3, -2, 0),
        display: &[],
    },
    Unit {
        name: "V.s/rad",
        base: b(1, 2, -2, -1, -1),
        display: &[],
    },
    Unit {
        name: "V/A",
        base: b(1, 2, -3, -2, 0),
        display: &[],
    },
    Unit {
        name: "A/V",
        base: b(-1, -2, 3, 2, 0),
        display: &[d("mA/V", 1e-3)],
    },
    Unit {
        name: "A.s/rad",
        base: b(0, 0, 1, 1, -1),
        display: &[],
    },
];

/// The unit with this name.
pub fn find(name: &str) -> Option<&'static Unit> {
    UNITS.iter().find(|u| u.name == name)
}
