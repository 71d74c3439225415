//! The attribute values of FMI 2.0 that are one word out of a fixed list.

/// An enum whose variants are spelt in the XML as the given words, with `name` (the XML
/// spelling, also its `Display`) and `parse` (the reverse, `None` for any other word).
macro_rules! xml_enum {
    ($(#[$meta:meta])* $type:ident { $($(#[$variant_meta:meta])* $variant:ident = $text:literal,)* }) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum $type {
            $($(#[$variant_meta])* $variant,)*
        }

        impl $type {
            /// The spelling in `modelDescription.xml`.
            pub fn name(self) -> &'static str {
                match self {
                    $($type::$variant => $text,)*
                }
            }

            /// The value spelt `text` in `modelDescription.xml`.
            pub fn parse(text: &str) -> Option<$type> {
                match text {
                    $($text => Some($type::$variant),)*
                    _ => None,
                }
            }
        }

        impl std::fmt::Display for $type {
            fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.pad(self.name())
            }
        }
    };
}

xml_enum! {
    /// How a variable is connected to the outside world (FMI 2.0 `causality`; default `local`).
    #[derive(Default)]
    Causality {
        Parameter = "parameter",
        CalculatedParameter = "calculatedParameter",
        Input = "input",
        Output = "output",
        #[default]
        Local = "local",
        Independent = "independent",
    }
}

xml_enum! {
    /// When a variable may change (FMI 2.0 `variability`; default `continuous`).
    #[derive(Default)]
    Variability {
        Constant = "constant",
        Fixed = "fixed",
        Tunable = "tunable",
        Discrete = "discrete",
        #[default]
        Continuous = "continuous",
    }
}

xml_enum! {
    /// How a variable's start value is used at initialization (FMI 2.0 `initial`).
    Initial {
        Exact = "exact",
        Approx = "approx",
        Calculated = "calculated",
    }
}

xml_enum! {
    /// The type element of a scalar variable.
    VarType {
        Real = "Real",
        Integer = "Integer",
        Boolean = "Boolean",
        String = "String",
        /// Exchanged as Integer (fmi2GetInteger), as the standard says.
        Enumeration = "Enumeration",
    }
}

impl Initial {
    /// The `initial` that FMI 2.0 (section 2.2.7, the table of causality against
    /// variability) implies when the attribute is missing; `None` where the standard
    /// allows no `initial` (inputs, the independent variable, illegal combinations).
    pub fn default_for(causality: Causality, variability: Variability) -> Option<Initial> {
        use Causality as C;
        use Variability as V;
        match (causality, variability) {
            (C::Parameter, V::Fixed | V::Tunable) | (C::Output | C::Local, V::Constant) => Some(Initial::Exact),
            (C::CalculatedParameter | C::Local, V::Fixed | V::Tunable)
            | (C::Output | C::Local, V::Discrete | V::Continuous) => Some(Initial::Calculated),
            _ => None,
        }
    }
}

impl VarType {
    /// The get/set family used on the wire; Enumeration travels as Integer.
    pub fn wire(self) -> VarType {
        if self == VarType::Enumeration {
            VarType::Integer
        } else {
            self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spellings_are_those_of_the_standard() {
        assert_eq!(
            Causality::parse("calculatedParameter"),
            Some(Causality::CalculatedParameter)
        );
        assert_eq!(Causality::Independent.to_string(), "independent");
        assert_eq!(Variability::parse("constant"), Some(Variability::Constant));
        assert_eq!(Initial::Approx.name(), "approx");
        assert_eq!(VarType::parse("Enumeration"), Some(VarType::Enumeration));
        assert_eq!(Causality::parse("Output"), None, "spellings are case-sensitive");
        assert_eq!(VarType::parse("real"), None);
    }

    #[test]
    fn defaults_follow_the_standard() {
        assert_eq!(Causality::default(), Causality::Local);
        assert_eq!(Variability::default(), Variability::Continuous);
        let initial = Initial::default_for;
        assert_eq!(
            initial(Causality::Parameter, Variability::Tunable),
            Some(Initial::Exact)
        );
        assert_eq!(initial(Causality::Output, Variability::Constant), Some(Initial::Exact));
        assert_eq!(
            initial(Causality::CalculatedParameter, Variability::Fixed),
            Some(Initial::Calculated)
        );
        assert_eq!(
            initial(Causality::Local, Variability::Tunable),
            Some(Initial::Calculated)
        );
        assert_eq!(
            initial(Causality::Output, Variability::Continuous),
            Some(Initial::Calculated)
        );
        assert_eq!(initial(Causality::Input, Variability::Continuous), None);
        assert_eq!(initial(Causality::Independent, Variability::Continuous), None);
        assert_eq!(initial(Causality::Parameter, Variability::Continuous), None);
    }

    #[test]
    fn enumerations_travel_as_integers() {
        assert_eq!(VarType::Enumeration.wire(), VarType::Integer);
        assert_eq!(VarType::Boolean.wire(), VarType::Boolean);
    }
}
