//! `--script "<seconds>:<name>[=<value>];…"`: what a headless run asks of its actor, and when.
//! `speed` (m/s) and `turn` (degrees per second) steer it; any other name is a parameter of
//! its state machine: `name=<number>` a float, `name=true|false` a bool, a bare `name` a
//! trigger. E.g. `"0:speed=1;2:speed=2.5;4:speed=0"`.

use std::fmt;

/// One cue of a script: at `at` seconds, set `name` (to `value`, or trigger it).
#[derive(Clone, Debug, PartialEq)]
pub struct Cue {
    /// Seconds from the run's start.
    pub at: f32,
    /// What to set.
    pub name: String,
    /// Its value; `None` triggers it.
    pub value: Option<CueValue>,
}

/// A cue's value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CueValue {
    /// A number.
    Float(f32),
    /// A switch.
    Bool(bool),
}

/// A parsed `--script`: its cues in time order (cues at one time in the order written).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Script(pub Vec<Cue>);

impl Script {
    /// `text` read as cues separated by `;` (blanks around them allowed, empty ones skipped).
    ///
    /// # Errors
    /// The cue that is not `<seconds>:<name>[=<value>]`, a time that is not a finite number of
    /// at least 0, or a value that is neither a number nor `true`/`false`, named.
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut cues = Vec::new();
        for cue in text.split(';').map(str::trim).filter(|c| !c.is_empty()) {
            let bad = |why: &str| format!("script cue {cue:?}: {why}");
            let (at, rest) = cue
                .split_once(':')
                .ok_or_else(|| bad("not <seconds>:<name>[=<value>]"))?;
            let at: f32 = at
                .trim()
                .parse()
                .ok()
                .filter(|t: &f32| t.is_finite() && *t >= 0.0)
                .ok_or_else(|| bad("the time is not a number of seconds of at least 0"))?;
            let (name, value) = match rest.split_once('=') {
                Some((name, value)) => (name.trim(), Some(value.trim())),
                None => (rest.trim(), None),
            };
            if name.is_empty() {
                return Err(bad("no name"));
            }
            let value = match value {
                None => None,
                Some("true") => Some(CueValue::Bool(true)),
                Some("false") => Some(CueValue::Bool(false)),
                Some(v) => Some(CueValue::Float(
                    v.parse()
                        .ok()
                        .filter(|x: &f32| x.is_finite())
                        .ok_or_else(|| bad("the value is not a number, true or false"))?,
                )),
            };
            cues.push(Cue {
                at,
                name: name.to_owned(),
                value,
            });
        }
        cues.sort_by(|a, b| a.at.total_cmp(&b.at));
        Ok(Self(cues))
    }
}

impl fmt::Display for Cue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.at, self.name)?;
        match self.value {
            Some(CueValue::Float(v)) => write!(f, "={v}"),
            Some(CueValue::Bool(v)) => write!(f, "={v}"),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cues_read_in_time_order_with_their_values() {
        let script = Script::parse(" 2:jump; 0:speed=1 ;;3.5:wave;1:moving=true").unwrap();
        let read: Vec<String> = script.0.iter().map(ToString::to_string).collect();
        assert_eq!(read, ["0:speed=1", "1:moving=true", "2:jump", "3.5:wave"]);
    }

    #[test]
    fn bad_cues_are_named() {
        for (text, says) in [
            ("speed=1", "not <seconds>:<name>"),
            ("x:speed=1", "the time is not"),
            ("-1:jump", "the time is not"),
            ("1:", "no name"),
            ("1:speed=fast", "the value is not"),
        ] {
            let error = Script::parse(text).unwrap_err();
            assert!(error.contains(says) && error.contains(text), "{error}");
        }
    }
}
