//! Stable diagnostic codes. Each has a long explanation with an example and its
//! fix in `docs/codes/`, printed by `vfc explain CODE`. Codes never change
//! meaning; retired codes are not reused.

use super::diagnostic::Severity;

macro_rules! codes {
    ($($variant:ident = $code:literal, $severity:ident, $summary:literal;)*) => {
        /// A diagnostic code.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        #[non_exhaustive]
        pub enum Code {
            $(#[doc = $summary] $variant,)*
        }

        impl Code {
            /// Every code, in order.
            pub const ALL: &'static [Code] = &[$(Code::$variant,)*];

            /// The code as written: `E0101`.
            pub fn as_str(self) -> &'static str {
                match self { $(Code::$variant => $code,)* }
            }

            /// Error or warning.
            pub fn severity(self) -> Severity {
                match self { $(Code::$variant => Severity::$severity,)* }
            }

            /// One line saying what the code is about.
            pub fn summary(self) -> &'static str {
                match self { $(Code::$variant => $summary,)* }
            }

            /// The long explanation, with an example and its fix (Markdown).
            pub fn explain(self) -> &'static str {
                match self {
                    $(Code::$variant => include_str!(concat!("../../docs/codes/", $code, ".md")),)*
                }
            }
        }
    };
}

codes! {
    Syntax = "E0001", Error, "the text is not valid .vf syntax";
    Io = "E0002", Error, "a file named by `include` or `robot` cannot be read";
    IncludeCycle = "E0003", Error, "files include each other in a cycle";
    Robot = "E0004", Error, "the robot file is not a valid manifest or URDF";
    Encoding = "E0005", Error, "a file that is not UTF-8 text";
    UnknownFrame = "E0101", Error, "a frame that is not declared or not in the robot";
    UnknownSensor = "E0102", Error, "a sensor that is not declared or not in the robot";
    UnknownGroup = "E0103", Error, "a slack group that is not declared";
    UnknownKind = "E0104", Error, "a fixture kind the language does not have";
    UnknownParameter = "E0105", Error, "a clause the fixture's kind does not have";
    UnknownName = "E0106", Error, "a name that is no constant, parameter or allowed word";
    UnknownJoint = "E0107", Error, "a joint that the joint set does not have";
    Duplicate = "E0201", Error, "a name declared twice";
    Missing = "E0202", Error, "a required parameter is missing";
    Repeated = "E0203", Error, "a parameter is given twice";
    EmptyFixture = "E0204", Error, "a fixture without a kind";
    Type = "E0301", Error, "a value of the wrong type (number, vector, frame, ...)";
    Length = "E0302", Error, "a vector or list of the wrong length";
    JointCount = "E0303", Error, "more joints than the robot has, or an index beyond them";
    SensorKind = "E0304", Error, "a sensor of the wrong kind";
    Unit = "E0305", Error, "a quantity in the wrong unit (a length where an angle is expected)";
    Role = "E0306", Error, "a constraint kind used as an objective, or the reverse";
    UnknownUnit = "E0307", Error, "a unit the language does not have";
    Bounds = "E0401", Error, "a lower limit above the upper one";
    Negative = "E0402", Error, "a negative cost or weight";
    ZeroVector = "E0403", Error, "a zero vector where a direction is needed";
    NotPositive = "E0404", Error, "a radius, size or time that is not positive";
    Range = "E0405", Error, "a value outside its allowed range";
    GroupSize = "E0406", Error, "a slack group whose size cannot match the fixture's rows";
    Priority = "E0407", Error, "a priority that is not a whole number from 1 to 255, or not fixed at load";
    NotFixed = "E0408", Error, "a constant or a parameter's default that uses a runtime parameter";
    EmptyRegion = "E0501", Error, "hard constraints on one frame that no pose satisfies together";
    UnusedGroup = "W0001", Warning, "a slack group no fixture uses";
    Unused = "W0002", Warning, "a declaration, constant or parameter nothing uses";
    HardwareLevel = "W0003", Warning, "a priority that puts a fixture level with or above the joint limits";
    PlainNumber = "W0004", Warning, "a number without a unit where a quantity with one is expected";
}

/// A text that names no diagnostic code.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{0}` is not a diagnostic code; codes look like E0101 or W0002")]
pub struct UnknownCode(pub String);

impl std::str::FromStr for Code {
    type Err = UnknownCode;

    /// Reads `E0101` (case-insensitive; `0101` and `e101` too).
    fn from_str(text: &str) -> Result<Self, UnknownCode> {
        let unknown = || UnknownCode(text.to_string());
        let t = text.trim().to_ascii_uppercase();
        let digits = t.trim_start_matches(['E', 'W']);
        let number: u32 = digits.parse().map_err(|_| unknown())?;
        let warning = t.starts_with('W');
        Code::ALL
            .iter()
            .copied()
            .find(|c| {
                let s = c.as_str();
                s[1..].parse::<u32>() == Ok(number)
                    && (s.starts_with('W') == warning || !t.starts_with(['E', 'W']))
            })
            .ok_or_else(unknown)
    }
}

impl std::fmt::Display for Code {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}
