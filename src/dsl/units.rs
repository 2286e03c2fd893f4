//! Physical units of the `.vf` language: parsing unit expressions such as `mm`,
//! `deg/s`, `N m` or `mm/N`, converting to SI, and checking dimensions.
//!
//! A [`Dimension`] is a vector of exponents over four base quantities: length
//! (m), angle (rad), time (s) and force (N). Angles are a base quantity of their
//! own so that a length given where an angle is expected is an error; force is
//! one too, because fixtures never need mass on its own.
//!
//! ```
//! use vfc::dsl::units::{Dimension, Unit};
//!
//! let u: Unit = "mm/N".parse().unwrap();
//! assert!((u.scale - 1e-3).abs() < 1e-18);
//! assert_eq!(u.dimension, Dimension::LENGTH.per(Dimension::FORCE));
//! assert_eq!("deg".parse::<Unit>().unwrap().dimension, Dimension::ANGLE);
//! ```

use std::fmt;
use std::str::FromStr;

/// Exponents of length, angle, time and force.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Dimension {
    /// Exponent of length (m).
    pub length: i8,
    /// Exponent of angle (rad).
    pub angle: i8,
    /// Exponent of time (s).
    pub time: i8,
    /// Exponent of force (N).
    pub force: i8,
}

impl Dimension {
    /// A plain number.
    pub const NONE: Dimension = Dimension {
        length: 0,
        angle: 0,
        time: 0,
        force: 0,
    };
    /// Metres.
    pub const LENGTH: Dimension = Dimension {
        length: 1,
        ..Self::NONE
    };
    /// Radians.
    pub const ANGLE: Dimension = Dimension {
        angle: 1,
        ..Self::NONE
    };
    /// Seconds.
    pub const TIME: Dimension = Dimension {
        time: 1,
        ..Self::NONE
    };
    /// Newtons.
    pub const FORCE: Dimension = Dimension {
        force: 1,
        ..Self::NONE
    };
    /// Newton metres.
    pub const TORQUE: Dimension = Dimension {
        length: 1,
        force: 1,
        ..Self::NONE
    };

    /// The product of two dimensions.
    pub fn times(self, o: Dimension) -> Dimension {
        Dimension {
            length: self.length + o.length,
            angle: self.angle + o.angle,
            time: self.time + o.time,
            force: self.force + o.force,
        }
    }

    /// The quotient of two dimensions.
    pub fn per(self, o: Dimension) -> Dimension {
        self.times(Dimension {
            length: -o.length,
            angle: -o.angle,
            time: -o.time,
            force: -o.force,
        })
    }
}

impl fmt::Display for Dimension {
    /// Writes the SI unit, such as `m/N`, `rad/s` or `1` for a plain number.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts = [
            ("m", self.length),
            ("rad", self.angle),
            ("s", self.time),
            ("N", self.force),
        ];
        let write = |f: &mut fmt::Formatter<'_>, sign: i8| -> Result<bool, fmt::Error> {
            let mut any = false;
            for (name, e) in parts {
                if e * sign > 0 {
                    if any {
                        f.write_str(" ")?;
                    }
                    f.write_str(name)?;
                    if e * sign > 1 {
                        write!(f, "^{}", e * sign)?;
                    }
                    any = true;
                }
            }
            Ok(any)
        };
        let numerator = write(f, 1)?;
        if !numerator {
            f.write_str("1")?;
        }
        if parts.iter().any(|&(_, e)| e < 0) {
            let denominators = parts.iter().filter(|&&(_, e)| e < 0).count();
            f.write_str("/")?;
            if denominators > 1 {
                f.write_str("(")?;
            }
            write(f, -1)?;
            if denominators > 1 {
                f.write_str(")")?;
            }
        }
        Ok(())
    }
}

/// A unit: the factor to SI and the dimension.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    /// Multiply a value in this unit by `scale` to get SI.
    pub scale: f64,
    /// What it measures.
    pub dimension: Dimension,
}

/// Why a unit expression could not be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum UnitError {
    /// A name that is not a unit.
    #[error(
        "unknown unit `{0}`; known: m, cm, mm, um, rad, mrad, deg, s, ms, N, mN and 1 (products by space, quotients by /)"
    )]
    Unknown(String),
    /// An empty expression or a dangling `/`.
    #[error("incomplete unit expression `{0}`")]
    Incomplete(String),
}

/// The unit names the language knows (products and quotients of them are
/// units too: `mm/N`, `rad/(N m)`).
pub const UNIT_NAMES: &[&str] = &[
    "m", "cm", "mm", "um", "rad", "mrad", "deg", "s", "ms", "N", "mN",
];

fn base(name: &str) -> Option<Unit> {
    let (scale, dimension) = match name {
        "m" => (1.0, Dimension::LENGTH),
        "cm" => (1e-2, Dimension::LENGTH),
        "mm" => (1e-3, Dimension::LENGTH),
        "um" => (1e-6, Dimension::LENGTH),
        "rad" => (1.0, Dimension::ANGLE),
        "mrad" => (1e-3, Dimension::ANGLE),
        "deg" => (std::f64::consts::PI / 180.0, Dimension::ANGLE),
        "s" => (1.0, Dimension::TIME),
        "ms" => (1e-3, Dimension::TIME),
        "N" => (1.0, Dimension::FORCE),
        "mN" => (1e-3, Dimension::FORCE),
        "1" => (1.0, Dimension::NONE),
        _ => return None,
    };
    Some(Unit { scale, dimension })
}

/// A product of unit names separated by spaces (`N m`).
fn product(text: &str, whole: &str) -> Result<Unit, UnitError> {
    let mut unit = Unit {
        scale: 1.0,
        dimension: Dimension::NONE,
    };
    let mut any = false;
    for name in text.split_whitespace() {
        let b = base(name).ok_or_else(|| UnitError::Unknown(name.to_string()))?;
        unit.scale *= b.scale;
        unit.dimension = unit.dimension.times(b.dimension);
        any = true;
    }
    if !any {
        return Err(UnitError::Incomplete(whole.to_string()));
    }
    Ok(unit)
}

impl FromStr for Unit {
    type Err = UnitError;

    /// Reads `a b / c d / e`: products separated by `/`, each divisor dividing
    /// what stands before it. Parentheses around a divisor are allowed (`rad/(N m)`).
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let mut parts = text.split('/');
        let first = parts.next().unwrap_or_default();
        let mut unit = product(
            first.trim().trim_start_matches('(').trim_end_matches(')'),
            text,
        )?;
        for divisor in parts {
            let d = divisor.trim().trim_start_matches('(').trim_end_matches(')');
            let d = product(d, text)?;
            unit.scale /= d.scale;
            unit.dimension = unit.dimension.per(d.dimension);
        }
        Ok(unit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_convert_to_si() {
        let u = |s: &str| s.parse::<Unit>().unwrap();
        assert_eq!(u("cm").scale, 1e-2);
        assert!((u("deg").scale - 0.017453292519943295).abs() < 1e-18);
        assert_eq!(u("N m").dimension, Dimension::TORQUE);
        assert_eq!(u("deg/s").dimension, Dimension::ANGLE.per(Dimension::TIME));
        assert!((u("mm/N").scale - 1e-3).abs() < 1e-18);
        assert_eq!(
            u("rad/(N m)").dimension,
            Dimension::ANGLE.per(Dimension::TORQUE)
        );
        assert_eq!(
            u("m/s/s").dimension,
            Dimension::LENGTH.per(Dimension::TIME).per(Dimension::TIME)
        );
        assert_eq!(
            u("(N m)/s").dimension,
            Dimension::TORQUE.per(Dimension::TIME)
        );
        assert_eq!(u("1/s").dimension, Dimension::NONE.per(Dimension::TIME));
    }

    #[test]
    fn bad_units_say_what_is_wrong() {
        assert_eq!(
            "inch".parse::<Unit>(),
            Err(UnitError::Unknown("inch".into()))
        );
        assert_eq!(
            "mm/".parse::<Unit>(),
            Err(UnitError::Incomplete("mm/".into()))
        );
        assert_eq!("".parse::<Unit>(), Err(UnitError::Incomplete("".into())));
    }

    #[test]
    fn dimensions_print_as_si_units() {
        let u = |s: &str| s.parse::<Unit>().unwrap().dimension.to_string();
        assert_eq!(u("mm/N"), "m/N");
        assert_eq!(u("deg/s"), "rad/s");
        assert_eq!(u("rad/(N m)"), "rad/(m N)");
        assert_eq!(u("N m"), "m N");
        assert_eq!(Dimension::NONE.per(Dimension::TIME).to_string(), "1/s");
        assert_eq!(
            Dimension::LENGTH.times(Dimension::LENGTH).to_string(),
            "m^2"
        );
    }
}
