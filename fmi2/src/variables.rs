//! The variable table: each model variable is declared exactly once, as a
//! [`Variable`] in its crate's table (see [`crate::variables!`]). Value
//! references, the start values, the range checks of the export layer, the
//! generated `modelDescription.xml` and the documentation's variable table
//! all come from that one declaration.

use serde::{Deserialize, Serialize};

/// FMI 2.0 causality of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
}

/// FMI 2.0 variability of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// FMI 2.0 `initial` attribute.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

/// The FMI base type of a variable and its start value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

/// The FMI base type of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
}

impl Start {
    /// The FMI type of this start value.
    pub const fn var_type(&self) -> VarType {
        match self {
            Start::Real(_) => VarType::Real,
            Start::Integer(_) => VarType::Integer,
            Start::Boolean(_) => VarType::Boolean,
        }
    }
}

/// One model variable, as declared in a model's variable table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variable {
    pub name: &'static str,
    pub description: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    /// Start value; for outputs and calculated parameters it is the value
    /// before initialization (written to the XML only where FMI 2.0 allows).
    pub start: Start,
    /// Unit name from [`crate::units::UNITS`] (Real only).
    pub unit: Option<&'static str>,
    /// Display unit name declared under that unit (Real only).
    pub display_unit: Option<&'static str>,
    /// Inclusive allowed range, checked by the export layer on every set and
    /// again at initialization.
    pub min: Option<f64>,
    pub max: Option<f64>,
}

impl Variable {
    /// The declared range within the finite numbers (±f64::MAX where a
    /// bound is not declared or not finite): a value is in it if and only
    /// if it is finite and within the declared bounds.
    pub const fn finite_range(&self) -> (f64, f64) {
        let lo = match self.min {
            Some(m) if m > -f64::MAX => m,
            _ => -f64::MAX,
        };
        let hi = match self.max {
            Some(m) if m < f64::MAX => m,
            _ => f64::MAX,
        };
        (lo, hi)
    }

    const fn new(
        name: &'static str,
        causality: Causality,
        variability: Variability,
        start: Start,
    ) -> Self {
        Variable {
            name,
            description: "",
            causality,
            variability,
            start,
            unit: None,
            display_unit: None,
            min: None,
            max: None,
        }
    }

    /// A fixed Real parameter with a start value.
    pub const fn parameter(name: &'static str, start: f64) -> Self {
        Self::new(
            name,
            Causality::Parameter,
            Variability::Fixed,
            Start::Real(start),
        )
    }
    /// A tunable Real parameter (may be set between steps).
    pub const fn tunable(name: &'static str, start: f64) -> Self {
        Self::new(
            name,
            Causality::Parameter,
            Variability::Tunable,
            Start::Real(start),
        )
    }
    /// A fixed Integer parameter (e.g. a mode selector).
    pub const fn integer_parameter(name: &'static str, start: i32) -> Self {
        Self::new(
            name,
            Causality::Parameter,
            Variability::Fixed,
            Start::Integer(start),
        )
    }
    /// A fixed Boolean parameter.
    pub const fn boolean_parameter(name: &'static str, start: bool) -> Self {
        Self::new(
            name,
            Causality::Parameter,
            Variability::Fixed,
            Start::Boolean(start),
        )
    }
    /// A continuous Real input with a start value.
    pub const fn input(name: &'static str, start: f64) -> Self {
        Self::new(
            name,
            Causality::Input,
            Variability::Continuous,
            Start::Real(start),
        )
    }
    /// A discrete Boolean input with a start value.
    pub const fn boolean_input(name: &'static str, start: bool) -> Self {
        Self::new(
            name,
            Causality::Input,
            Variability::Discrete,
            Start::Boolean(start),
        )
    }
    /// A continuous Real output (initial = calculated).
    pub const fn output(name: &'static str) -> Self {
        Self::new(
            name,
            Causality::Output,
            Variability::Continuous,
            Start::Real(0.0),
        )
    }
    /// A discrete Boolean output (initial = calculated).
    pub const fn boolean_output(name: &'static str) -> Self {
        Self::new(
            name,
            Causality::Output,
            Variability::Discrete,
            Start::Boolean(false),
        )
    }
    /// A Real parameter computed from others at initialization.
    pub const fn calculated_parameter(name: &'static str) -> Self {
        Self::new(
            name,
            Causality::CalculatedParameter,
            Variability::Fixed,
            Start::Real(0.0),
        )
    }

    /// Sets the description.
    pub const fn describe(mut self, description: &'static str) -> Self {
        self.description = description;
        self
    }
    /// Sets the (SI) unit, one of [`crate::units::UNITS`].
    pub const fn unit(mut self, unit: &'static str) -> Self {
        self.unit = Some(unit);
        self
    }
    /// Sets the unit and the display unit (e.g. `"N"`, `"lbf"`).
    pub const fn unit_display(mut self, unit: &'static str, display: &'static str) -> Self {
        self.unit = Some(unit);
        self.display_unit = Some(display);
        self
    }
    /// Sets the inclusive allowed range.
    pub const fn range(mut self, min: f64, max: f64) -> Self {
        self.min = Some(min);
        self.max = Some(max);
        self
    }
    /// Sets only the lower bound.
    pub const fn min(mut self, min: f64) -> Self {
        self.min = Some(min);
        self
    }
    /// Sets only the upper bound.
    pub const fn max(mut self, max: f64) -> Self {
        self.max = Some(max);
        self
    }
    /// Makes a parameter tunable (settable in step mode).
    pub const fn tunable_(mut self) -> Self {
        self.variability = Variability::Tunable;
        self
    }

    /// The FMI type.
    pub const fn var_type(&self) -> VarType {
        self.start.var_type()
    }

    /// The `initial` attribute FMI 2.0 requires for this causality/variability.
    pub const fn initial(&self) -> Option<Initial> {
        match (self.causality, self.variability) {
            (Causality::Parameter, _) => Some(Initial::Exact),
            (Causality::CalculatedParameter, _) => Some(Initial::Calculated),
            (Causality::Output, _) => Some(Initial::Calculated),
            (Causality::Local, Variability::Constant) => Some(Initial::Exact),
            (Causality::Local, _) => Some(Initial::Calculated),
            (Causality::Input, _) => None,
        }
    }

    /// Whether the XML carries a start value (FMI 2.0: required for
    /// parameters and inputs, forbidden for initial = calculated).
    pub const fn has_start(&self) -> bool {
        !matches!(self.initial(), Some(Initial::Calculated))
    }

    /// Checks a Real value against the declared range. The error text names
    /// the variable and the allowed range.
    #[inline]
    pub fn check_real(&self, value: f64) -> Result<(), String> {
        let lo = self.min.unwrap_or(f64::NEG_INFINITY);
        let hi = self.max.unwrap_or(f64::INFINITY);
        // Finite and in range (NaN fails every comparison): what
        // `refuse_real` accepts, without building its message.
        if value.is_finite() && value >= lo && value <= hi {
            return Ok(());
        }
        self.refuse_real(value)
    }

    #[cold]
    fn refuse_real(&self, value: f64) -> Result<(), String> {
        if value.is_nan() {
            return Err(format!(
                "{} = NaN is not a number; allowed range {}",
                self.name,
                self.range_text()
            ));
        }
        let below = self.min.is_some_and(|m| value < m);
        let above = self.max.is_some_and(|m| value > m);
        if below || above || value.is_infinite() {
            return Err(format!(
                "{} = {} is out of range; allowed range {}",
                self.name,
                value,
                self.range_text()
            ));
        }
        Ok(())
    }

    /// Checks an Integer value against the declared range.
    pub fn check_integer(&self, value: i32) -> Result<(), String> {
        self.check_real(f64::from(value))
    }

    /// The allowed range as text, e.g. `[0, 1e9]` or `(-inf, inf)`.
    pub fn range_text(&self) -> String {
        let lo = self.min.map_or("-inf".to_string(), |v| format!("{v}"));
        let hi = self.max.map_or("inf".to_string(), |v| format!("{v}"));
        let unit = self.unit.map(|u| format!(" {u}")).unwrap_or_default();
        format!("[{lo}, {hi}]{unit}")
    }
}

/// Declares a model's variable table once: an enum whose discriminants are
/// the value references, and the `VARIABLES` slice indexed by them.
///
/// ```
/// use fmi2::{variables, Variable};
/// variables! {
///     /// Variables of a test model.
///     pub enum Var {
///         Gain = Variable::parameter("gain", 2.0).range(0.0, 10.0),
///         Out = Variable::output("out"),
///     }
/// }
/// assert_eq!(Var::Out as u32, 1);
/// assert_eq!(Var::VARIABLES[1].name, "out");
/// assert_eq!(Var::from_vr(0), Some(Var::Gain));
/// ```
#[macro_export]
macro_rules! variables {
    ($(#[$meta:meta])* $vis:vis enum $name:ident { $($(#[$vmeta:meta])* $var:ident = $def:expr),* $(,)? }) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        #[repr(u32)]
        $vis enum $name { $($(#[$vmeta])* $var),* }

        impl $name {
            /// All variables, indexed by value reference.
            pub const VARIABLES: &'static [$crate::Variable] = &[$($def),*];
            /// All enum members, indexed by value reference.
            pub const ALL: &'static [$name] = &[$($name::$var),*];

            /// The member with this value reference.
            pub fn from_vr(vr: u32) -> Option<Self> {
                Self::ALL.get(vr as usize).copied()
            }
            /// The declaration of this variable.
            pub fn def(self) -> &'static $crate::Variable {
                &Self::VARIABLES[self as usize]
            }
            /// The value reference of this variable.
            pub const fn vr(self) -> u32 {
                self as u32
            }
        }

        impl From<$name> for usize {
            fn from(v: $name) -> usize {
                v as usize
            }
        }
    };
}

/// The current values of all variables of one instance, indexed by value
/// reference. Real, Integer and Boolean values are kept in their own
/// vectors, each as long as the table (entries of another type are unused).
#[derive(Debug, PartialEq, Serialize, Deserialize)]
pub struct Values {
    real: Vec<f64>,
    integer: Vec<i32>,
    boolean: Vec<bool>,
}

impl Clone for Values {
    fn clone(&self) -> Self {
        Values {
            real: self.real.clone(),
            integer: self.integer.clone(),
            boolean: self.boolean.clone(),
        }
    }

    /// Copies into the vectors already held (an FMU state overwritten at
    /// every step allocates nothing).
    fn clone_from(&mut self, source: &Self) {
        self.real.clone_from(&source.real);
        self.integer.clone_from(&source.integer);
        self.boolean.clone_from(&source.boolean);
    }
}

impl Values {
    /// Checks the current values of `vars` (indices into `table`) against
    /// their declared ranges: the first out of range, named.
    pub fn check_declared<V: Into<usize>>(
        &self,
        table: &[Variable],
        vars: impl IntoIterator<Item = V>,
    ) -> Result<(), String> {
        for var in vars {
            let i = var.into();
            let def = &table[i];
            match def.start {
                Start::Real(_) => def.check_real(self.real(i))?,
                Start::Integer(_) => def.check_integer(self.integer(i))?,
                Start::Boolean(_) => {}
            }
        }
        Ok(())
    }

    /// Values at their declared start values.
    pub fn from_table(table: &[Variable]) -> Self {
        let n = table.len();
        let mut v = Values {
            real: vec![0.0; n],
            integer: vec![0; n],
            boolean: vec![false; n],
        };
        for (i, var) in table.iter().enumerate() {
            match var.start {
                Start::Real(x) => v.real[i] = x,
                Start::Integer(x) => v.integer[i] = x,
                Start::Boolean(x) => v.boolean[i] = x,
            }
        }
        v
    }

    /// Number of variables.
    pub fn len(&self) -> usize {
        self.real.len()
    }
    /// Whether the table is empty.
    pub fn is_empty(&self) -> bool {
        self.real.is_empty()
    }

    /// The Real value of `var`.
    #[inline]
    pub fn real(&self, var: impl Into<usize>) -> f64 {
        self.real[var.into()]
    }
    /// Sets the Real value of `var`.
    #[inline]
    pub fn set_real(&mut self, var: impl Into<usize>, value: f64) {
        self.real[var.into()] = value;
    }
    /// The Integer value of `var`.
    #[inline]
    pub fn integer(&self, var: impl Into<usize>) -> i32 {
        self.integer[var.into()]
    }
    /// Sets the Integer value of `var`.
    #[inline]
    pub fn set_integer(&mut self, var: impl Into<usize>, value: i32) {
        self.integer[var.into()] = value;
    }
    /// The Boolean value of `var`.
    #[inline]
    pub fn boolean(&self, var: impl Into<usize>) -> bool {
        self.boolean[var.into()]
    }
    /// Sets the Boolean value of `var`.
    #[inline]
    pub fn set_boolean(&mut self, var: impl Into<usize>, value: bool) {
        self.boolean[var.into()] = value;
    }

    /// The Real values of all variables, by value reference (0 where a
    /// variable is not Real).
    #[inline]
    pub(crate) fn reals(&self) -> &[f64] {
        &self.real
    }
    /// The Integer values, as [`Values::reals`].
    #[inline]
    pub(crate) fn integers(&self) -> &[i32] {
        &self.integer
    }
    /// The Boolean values, as [`Values::reals`].
    #[inline]
    pub(crate) fn booleans(&self) -> &[bool] {
        &self.boolean
    }
}

/// The checks every variable table must pass (its crate's tests call it):
/// each unit is one `units` knows and each display unit one of its unit's,
/// and no two variables share a name. The first problem, named.
pub fn check_table(table: &[Variable]) -> Result<(), String> {
    let mut names = std::collections::HashSet::new();
    for v in table {
        if let Some(u) = v.unit {
            let unit =
                crate::units::find(u).ok_or_else(|| format!("{}: unknown unit {u}", v.name))?;
            if let Some(d) = v.display_unit {
                if !unit.display.iter().any(|x| x.name == d) {
                    return Err(format!("{}: display unit {d} is not one of {u}'s", v.name));
                }
            }
        }
        if !names.insert(v.name) {
            return Err(format!("{}: declared twice", v.name));
        }
    }
    Ok(())
}

/// Variables with every kind of range, and values on and beside their
/// edges (and the non-finite ones): the cases of the range checks' tests.
#[cfg(test)]
pub(crate) fn range_edge_cases() -> ([Variable; 5], [f64; 16]) {
    let vars = [
        Variable::input("free", 0.0),
        Variable::input("ranged", 0.0).range(-1.5, 2.0),
        Variable::input("above", 0.0).min(0.0),
        Variable::input("below", 0.0).max(-0.0),
        Variable::input("point", 1.0).range(1.0, 1.0),
    ];
    let values = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::MAX,
        f64::MIN,
        f64::MIN_POSITIVE,
        -f64::MIN_POSITIVE,
        0.0,
        -0.0,
        1.0,
        1.0 + f64::EPSILON,
        1.0 - f64::EPSILON / 2.0,
        -1.5,
        -1.5 - 1e-15,
        2.0,
        2.0 + 1e-15,
    ];
    (vars, values)
}

#[cfg(test)]
mod table_tests {
    use super::*;

    /// The fast path of `check_real` accepts exactly what its full check
    /// accepts, on the edges of every kind of range.
    #[test]
    fn check_real_accepts_what_the_full_check_accepts() {
        let (vars, values) = range_edge_cases();
        for var in &vars {
            for &x in &values {
                assert_eq!(
                    var.check_real(x).is_ok(),
                    var.refuse_real(x).is_ok(),
                    "{} = {x}",
                    var.name
                );
            }
        }
        assert!(vars[1]
            .check_real(2.5)
            .unwrap_err()
            .contains("out of range"));
    }

    /// Copying into existing values gives the source's values, in the
    /// memory the target already held.
    #[test]
    fn clone_from_copies_into_the_vectors_held() {
        let table = [
            Variable::input("a", 1.0),
            Variable::integer_parameter("n", 3),
            Variable::boolean_input("b", true),
        ];
        let mut source = Values::from_table(&table);
        source.set_real(0usize, 2.5);
        source.set_integer(1usize, 7);
        source.set_boolean(2usize, false);
        let mut target = Values::from_table(&table);
        let held = (
            target.real.as_ptr(),
            target.integer.as_ptr(),
            target.boolean.as_ptr(),
        );
        target.clone_from(&source);
        assert_eq!(target, source);
        let now = (
            target.real.as_ptr(),
            target.integer.as_ptr(),
            target.boolean.as_ptr(),
        );
        assert_eq!(now, held);
    }

    #[test]
    fn check_table_names_the_first_problem() {
        let good = [
            Variable::output("x").unit_display("m", "ft"),
            Variable::output("y"),
        ];
        assert_eq!(check_table(&good), Ok(()));
        let unknown = [Variable::output("x").unit("furlong")];
        assert!(check_table(&unknown)
            .unwrap_err()
            .contains("unknown unit furlong"));
        let display = [Variable::output("x").unit_display("m", "slug")];
        assert!(check_table(&display)
            .unwrap_err()
            .contains("display unit slug"));
        let twice = [Variable::output("x"), Variable::output("x")];
        assert!(check_table(&twice)
            .unwrap_err()
            .contains("x: declared twice"));
    }
}
