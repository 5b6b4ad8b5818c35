//! The enums a user picks by name (a sampler, a filter, an integrator, ...): each variant's name
//! and help are written once, in `choices!`, and read by the settings file (serde) and the
//! command line (`parser`, with the `cli` feature), so both accept the same names.

pub trait Choice: Copy + Sized + Send + Sync + 'static {
    /// Every variant, in the order a help lists them.
    const ALL: &'static [Self];
    /// Their names, in the same order.
    const NAMES: &'static [&'static str];

    /// The name a user writes.
    fn name(self) -> &'static str;

    /// The variant's doc comment, its lines joined.
    fn help(self) -> &'static str;

    /// The variant of that name.
    fn from_name(name: &str) -> Option<Self> {
        Self::NAMES.iter().position(|&n| n == name).map(|i| Self::ALL[i])
    }
}

/// clap's parser for a `Choice`: its names, each with its help (its doc's last period left out,
/// as clap's derive does).
#[cfg(feature = "cli")]
pub fn parser<T: Choice>() -> impl clap::builder::TypedValueParser<Value = T> {
    use clap::builder::TypedValueParser;
    let values = T::ALL.iter().map(|c| {
        let value = clap::builder::PossibleValue::new(c.name());
        match c.help().strip_suffix('.').unwrap_or(c.help()) {
            "" => value,
            help => value.help(help),
        }
    });
    clap::builder::PossibleValuesParser::new(values).map(|name| T::from_name(&name).expect("a name clap accepted"))
}

/// An enum whose variants a user names: `Variant = "name"`, each with its doc comment (the help)
/// and any other attribute (`#[default]`). It gets `name()`, `Choice`, `Display` (the name) and
/// serde's `Serialize` and `Deserialize` (by name, refusing others as serde does).
#[macro_export]
macro_rules! choices {
    (
        $(#[$meta:meta])*
        $vis:vis enum $name:ident {
            $( $(#[$($attr:tt)*])* $variant:ident = $text:literal, )*
        }
    ) => {
        $(#[$meta])*
        $vis enum $name {
            $( $(#[$($attr)*])* $variant, )*
        }

        impl $name {
            /// The name a user writes.
            pub fn name(self) -> &'static str {
                match self {
                    $( $name::$variant => $text, )*
                }
            }
        }

        impl $crate::choice::Choice for $name {
            const ALL: &'static [Self] = &[$($name::$variant),*];
            const NAMES: &'static [&'static str] = &[$($text),*];

            fn name(self) -> &'static str {
                $name::name(self)
            }

            fn help(self) -> &'static str {
                match self {
                    $( $name::$variant => concat!($($crate::__doc_text!($($attr)*)),*).trim_ascii(), )*
                }
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str($crate::choice::Choice::name(*self))
            }
        }

        impl serde::Serialize for $name {
            fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                serializer.serialize_str(self.name())
            }
        }

        impl<'de> serde::Deserialize<'de> for $name {
            fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                let text = String::deserialize(deserializer)?;
                <$name as $crate::choice::Choice>::from_name(&text)
                    .ok_or_else(|| serde::de::Error::unknown_variant(&text, <$name as $crate::choice::Choice>::NAMES))
            }
        }
    };
}

/// A doc attribute's text; nothing for any other attribute.
#[doc(hidden)]
#[macro_export]
macro_rules! __doc_text {
    (doc = $text:literal) => {
        $text
    };
    ($($other:tt)*) => {
        ""
    };
}
