//! The one definition of a named enum's words: `ALL`, `name`, `FromStr` (with the
//! message that lists the words) and `Display`, for every enum whose values are single
//! words in world files, the CLI and outputs.

/// Declares an enum whose every value has one word, and writes its `ALL` (in
/// declaration order), `name()`, `FromStr` ("unknown WHAT 'x'; expected one of: a, b")
/// and `Display` (the word). Serde's names are the type's own (`rename_all`); the test
/// below checks they are the words.
macro_rules! named_enum {
    (
        $(#[$meta:meta])*
        $vis:vis enum $name:ident ($what:literal) {
            $( $(#[$vmeta:meta])* $variant:ident = $word:literal ),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        $vis enum $name {
            $( $(#[$vmeta])* $variant ),+
        }

        impl $name {
            /// Every value, in declaration order (the order of the CLI and of reports).
            pub const ALL: [$name; [$($word),+].len()] = [$($name::$variant),+];

            /// The word in world files, on the command line and in outputs.
            pub fn name(self) -> &'static str {
                match self {
                    $($name::$variant => $word),+
                }
            }
        }

        impl std::str::FromStr for $name {
            type Err = String;
            fn from_str(s: &str) -> Result<Self, String> {
                $name::ALL.into_iter().find(|k| k.name() == s).ok_or_else(|| {
                    let words: Vec<&str> = $name::ALL.iter().map(|k| k.name()).collect();
                    format!(
                        "unknown {} '{s}'; expected one of: {}",
                        $what,
                        words.join(", ")
                    )
                })
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use crate::control::SafeAction;
    use crate::physics::EngineKind;
    use crate::run::{Outcome, RunStatus};
    use crate::scheme::{Activation, Scheme};
    use crate::solver::{SolverKind, Status};
    use crate::world::{StressMotion, StressShape};

    /// Every word parses back to its value, and serde writes the same word.
    macro_rules! check_words {
        ($($t:ty),+) => {$(
            for k in <$t>::ALL {
                assert_eq!(k.name().parse::<$t>(), Ok(k));
                assert_eq!(k.to_string(), k.name());
                let json = serde_json::to_string(&k).unwrap();
                assert_eq!(json, format!("\"{}\"", k.name()), "{}", stringify!($t));
            }
        )+};
    }

    #[test]
    fn serde_writes_each_word_and_each_word_parses_back() {
        check_words!(
            EngineKind, Scheme, SolverKind, Status, Outcome, RunStatus, SafeAction
        );
        for k in Activation::ALL {
            assert_eq!(k.name().parse::<Activation>(), Ok(k));
        }
        for k in StressMotion::ALL {
            assert_eq!(k.name().parse::<StressMotion>(), Ok(k));
        }
        for k in StressShape::ALL {
            assert_eq!(k.name().parse::<StressShape>(), Ok(k));
        }
    }

    #[test]
    fn a_bad_word_is_refused_with_what_was_expected() {
        assert_eq!(
            "warp".parse::<SafeAction>(),
            Err(
                "unknown safe action 'warp'; expected one of: none, track, avoid, relax, hold"
                    .into()
            )
        );
        assert_eq!(
            "fine".parse::<RunStatus>(),
            Err("unknown run status 'fine'; expected one of: completed, diverged".into())
        );
    }
}
