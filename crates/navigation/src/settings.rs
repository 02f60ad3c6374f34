//! The model's free parameters, by name, and the settings a user gives
//! with `--set NAME=VALUE`: ACT-R parameters (`:egs`, `:lf`, …) and the
//! navigation parameters of [`NAV_PARAMETERS`].

use actr_engine::ParamValue;

/// The numbers the paper leaves open (docs/navigation.md gives the
/// reasons, [`NAV_PARAMETERS`] the names).
#[derive(Clone, Debug, PartialEq)]
pub struct NavParams {
    /// Seconds: with a new way and a good known way, the known way is
    /// taken with probability `1 / (1 + (performance / explore_scale_s)^(w / s))`
    /// (w: explore_weight, s: the strategy's explore noise).
    pub explore_scale_s: f64,
    /// w: the utility EXPLOIT loses per e-fold of performance over the scale.
    pub explore_weight: f64,
    /// The act-r-noise s of the explore-or-exploit offset (w = s gives
    /// `1 / (1 + performance / scale)`).
    pub explore_noise_s: f64,
    /// The same s for the deterministic strategy: small, so its choice is
    /// nearly a threshold at the scale.
    pub deterministic_explore_noise_s: f64,
    /// Closer than this (cm) a way is a wall.
    pub wall_cm: f64,
    /// Performance of a way into a dead end (never taken again).
    pub dead_end: f64,
    /// Performance of a purged branch (taken only as a last resort).
    pub very_poor: f64,
    /// Performance a loop's way gets (the paper: a dead end).
    pub loop_mark: f64,
    /// Robustness beyond the paper: after this many purges in one run,
    /// dead-end marks count as poor ways (0: never).
    pub escape_after: f64,
    /// Deterministic strategy: utilities of explore-right, -straight, -left.
    pub perimeter_utilities: [f64; 3],
    /// Random-walk strategy: utility noise `:egs`.
    pub random_egs: f64,
    /// Random-walk strategy: reward at the goal and at a dead end.
    pub goal_reward: f64,
    pub dead_end_reward: f64,
    /// Gaussian strategy: centres of the offsets for right, straight, left.
    pub gaussian_centres: [f64; 3],
    /// Gaussian strategy: the act-r-noise s around the centres.
    pub gaussian_s: f64,
    /// The simulated robot: driving speed (cm/s) and turning speed (°/s).
    pub speed_cm_s: f64,
    pub turn_deg_s: f64,
}

impl Default for NavParams {
    fn default() -> Self {
        NavParams {
            explore_scale_s: 60.0,
            explore_weight: 0.5,
            explore_noise_s: 0.5,
            deterministic_explore_noise_s: 0.02,
            wall_cm: 40.0,
            dead_end: 10_000.0,
            very_poor: 5_000.0,
            loop_mark: 10_000.0,
            escape_after: 2.0,
            perimeter_utilities: [2.0, 1.0, 0.0],
            random_egs: 1.0,
            goal_reward: 100.0,
            dead_end_reward: -20.0,
            gaussian_centres: [4.0, 2.0, 0.0],
            gaussian_s: 0.5,
            speed_cm_s: 25.0,
            turn_deg_s: 150.0,
        }
    }
}

/// A navigation parameter: its name for `--set`, what it is, and where
/// its value lives.
pub struct NavParameter {
    pub name: &'static str,
    pub description: &'static str,
    field: fn(&mut NavParams) -> &mut f64,
}

/// Every navigation parameter, by the name `--set` takes.
pub const NAV_PARAMETERS: &[NavParameter] = &[
    NavParameter {
        name: "explore-scale",
        description: "s: P(known way) = 1 / (1 + performance / scale)",
        field: |p| &mut p.explore_scale_s,
    },
    NavParameter {
        name: "explore-weight",
        description: "w: EXPLOIT's utility loss per e-fold of performance over the scale",
        field: |p| &mut p.explore_weight,
    },
    NavParameter {
        name: "explore-noise",
        description: "act-r-noise s of the explore-or-exploit offset",
        field: |p| &mut p.explore_noise_s,
    },
    NavParameter {
        name: "deterministic-explore-noise",
        description: "deterministic: act-r-noise s of the explore-or-exploit offset",
        field: |p| &mut p.deterministic_explore_noise_s,
    },
    NavParameter {
        name: "wall-cm",
        description: "a way closer than this (cm) is a wall",
        field: |p| &mut p.wall_cm,
    },
    NavParameter {
        name: "dead-end",
        description: "performance of a way into a dead end",
        field: |p| &mut p.dead_end,
    },
    NavParameter {
        name: "very-poor",
        description: "performance of a purged branch",
        field: |p| &mut p.very_poor,
    },
    NavParameter {
        name: "loop-mark",
        description: "performance a loop's way gets (the paper: dead end)",
        field: |p| &mut p.loop_mark,
    },
    NavParameter {
        name: "escape-after",
        description:
            "robustness: purges in a run after which dead ends count as poor ways (0: off)",
        field: |p| &mut p.escape_after,
    },
    NavParameter {
        name: "perimeter-right",
        description: "deterministic: utility of explore-right",
        field: |p| &mut p.perimeter_utilities[0],
    },
    NavParameter {
        name: "perimeter-straight",
        description: "deterministic: utility of explore-straight",
        field: |p| &mut p.perimeter_utilities[1],
    },
    NavParameter {
        name: "perimeter-left",
        description: "deterministic: utility of explore-left",
        field: |p| &mut p.perimeter_utilities[2],
    },
    NavParameter {
        name: "random-egs",
        description: "random: utility noise :egs",
        field: |p| &mut p.random_egs,
    },
    NavParameter {
        name: "goal-reward",
        description: "random: reward at the goal",
        field: |p| &mut p.goal_reward,
    },
    NavParameter {
        name: "dead-end-reward",
        description: "random: reward at a dead end",
        field: |p| &mut p.dead_end_reward,
    },
    NavParameter {
        name: "gaussian-right",
        description: "gaussian: centre of explore-right's offset",
        field: |p| &mut p.gaussian_centres[0],
    },
    NavParameter {
        name: "gaussian-straight",
        description: "gaussian: centre of explore-straight's offset",
        field: |p| &mut p.gaussian_centres[1],
    },
    NavParameter {
        name: "gaussian-left",
        description: "gaussian: centre of explore-left's offset",
        field: |p| &mut p.gaussian_centres[2],
    },
    NavParameter {
        name: "gaussian-s",
        description: "gaussian: act-r-noise s of the offsets",
        field: |p| &mut p.gaussian_s,
    },
    NavParameter {
        name: "speed",
        description: "simulated robot: driving speed, cm/s",
        field: |p| &mut p.speed_cm_s,
    },
    NavParameter {
        name: "turn-speed",
        description: "simulated robot: turning speed, degrees/s",
        field: |p| &mut p.turn_deg_s,
    },
];

impl NavParams {
    /// The value of a parameter of [`NAV_PARAMETERS`].
    pub fn get(&self, name: &str) -> Option<f64> {
        let mut copy = self.clone();
        NAV_PARAMETERS
            .iter()
            .find(|p| p.name == name)
            .map(|p| *(p.field)(&mut copy))
    }
}

/// Settings given by the user over the defaults: navigation parameters
/// and ACT-R parameters, applied after the strategy's own.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Settings {
    pub nav: NavParams,
    /// ACT-R parameters in the order given (name without the colon).
    pub actr: Vec<(String, ParamValue)>,
    /// Every `NAME=VALUE` as given, for records and fingerprints.
    pub given: Vec<(String, String)>,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SettingsError {
    #[error("{0:?} is not NAME=VALUE")]
    Syntax(String),
    #[error("unknown parameter {name}; ACT-R parameters start with a colon (:egs, :lf, :ans, …), navigation parameters are: {valid}")]
    Unknown { name: String, valid: String },
    #[error("{name}: {value:?} is not a number")]
    NotANumber { name: String, value: String },
    #[error("ACT-R parameter {name}: {message}")]
    Actr { name: String, message: String },
}

fn actr_value(text: &str) -> ParamValue {
    let t = text.trim();
    if let Ok(x) = t.parse::<f64>() {
        return ParamValue::Number(x);
    }
    match t.to_ascii_lowercase().as_str() {
        "t" | "true" => ParamValue::Bool(true),
        "nil" | "false" => ParamValue::Bool(false),
        _ => ParamValue::Name(t.to_string()),
    }
}

impl Settings {
    /// Add one `NAME=VALUE`.
    pub fn set(&mut self, spec: &str) -> Result<(), SettingsError> {
        let (name, value) = spec
            .split_once('=')
            .filter(|(n, v)| !n.trim().is_empty() && !v.trim().is_empty())
            .ok_or_else(|| SettingsError::Syntax(spec.to_string()))?;
        let (name, value) = (name.trim(), value.trim());
        if let Some(actr) = name.strip_prefix(':') {
            let v = actr_value(value);
            check_actr(actr, &v)?;
            self.actr.push((actr.to_ascii_lowercase(), v));
        } else {
            let p = NAV_PARAMETERS
                .iter()
                .find(|p| p.name == name.to_ascii_lowercase())
                .ok_or_else(|| SettingsError::Unknown {
                    name: name.to_string(),
                    valid: NAV_PARAMETERS
                        .iter()
                        .map(|p| p.name)
                        .collect::<Vec<_>>()
                        .join(", "),
                })?;
            let x: f64 = value
                .parse()
                .ok()
                .filter(|x: &f64| x.is_finite())
                .ok_or_else(|| SettingsError::NotANumber {
                    name: name.to_string(),
                    value: value.to_string(),
                })?;
            *(p.field)(&mut self.nav) = x;
        }
        self.given.push((name.to_string(), value.to_string()));
        Ok(())
    }

    /// Settings from several `NAME=VALUE`s.
    pub fn parse<'a>(specs: impl IntoIterator<Item = &'a str>) -> Result<Settings, SettingsError> {
        let mut s = Settings::default();
        for spec in specs {
            s.set(spec)?;
        }
        Ok(s)
    }
}

/// An ACT-R parameter name and value must be accepted by the engine:
/// tried on a throw-away model so that a typo fails before any run.
fn check_actr(name: &str, v: &ParamValue) -> Result<(), SettingsError> {
    let bad = |message: String| SettingsError::Actr {
        name: format!(":{}", name.to_ascii_lowercase()),
        message,
    };
    let (out, _, warnings) = actr_engine::Output::capture();
    let mut e = actr_engine::Engine::new(out);
    crate::host::register_offsets(&mut e, &NavParams::default(), crate::Strategy::Gaussian);
    e.load_str("(define-model check)")
        .map_err(|e| bad(e.to_string()))?;
    let m = e.model_mut().ok_or_else(|| bad("no model".into()))?;
    m.set_parameter(name, v).map_err(|e| bad(e.to_string()))?;
    let warnings = warnings.text();
    if warnings.contains("not the name of an available parameter") {
        return Err(bad("not a parameter of cognav's ACT-R".into()));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn navigation_and_actr_parameters_are_set_by_name() {
        let s = Settings::parse([":egs=0.5", "explore-scale=120", ":ul=t"]).unwrap();
        assert_eq!(s.nav.explore_scale_s, 120.0);
        assert_eq!(
            s.actr,
            vec![
                ("egs".to_string(), ParamValue::Number(0.5)),
                ("ul".to_string(), ParamValue::Bool(true))
            ]
        );
        assert_eq!(s.nav.get("explore-scale"), Some(120.0));
    }

    #[test]
    fn unknown_names_and_bad_values_are_clear_errors() {
        let e = Settings::parse(["explore-scal=1"]).unwrap_err();
        assert!(e.to_string().contains("explore-scale"), "{e}");
        assert!(matches!(
            Settings::parse(["wall-cm=far"]),
            Err(SettingsError::NotANumber { .. })
        ));
        assert!(matches!(
            Settings::parse(["wall-cm"]),
            Err(SettingsError::Syntax(_))
        ));
        assert!(matches!(
            Settings::parse([":egz=1"]),
            Err(SettingsError::Actr { .. })
        ));
        assert!(matches!(
            Settings::parse([":egs=fast"]),
            Err(SettingsError::Actr { .. })
        ));
    }

    #[test]
    fn every_parameter_has_a_distinct_name_and_a_default() {
        let p = NavParams::default();
        for (i, a) in NAV_PARAMETERS.iter().enumerate() {
            assert!(p.get(a.name).is_some());
            assert!(NAV_PARAMETERS[i + 1..].iter().all(|b| b.name != a.name));
        }
    }
}
