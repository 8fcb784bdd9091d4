//! A machine's parameter values: what the game sets and a step reads.

use super::definition::{ParameterId, StateMachine};
use super::desc::ParameterKind;

/// A machine's parameter values, set by the game and read by
/// [`StateMachineInstance::step`](super::StateMachineInstance::step).
#[derive(Clone, Debug, PartialEq)]
pub struct Parameters {
    values: Vec<Value>,
}

/// One parameter's value; a trigger counts its requests, so an instance can tell a new one
/// from one it consumed.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Value {
    Float(f32),
    Bool(bool),
    Trigger(u32),
}

impl Parameters {
    /// `machine`'s parameters at their defaults, no trigger set.
    #[must_use]
    pub fn new(machine: &StateMachine) -> Self {
        let values = machine
            .parameters()
            .map(|(_, kind)| match kind {
                ParameterKind::Float(v) => Value::Float(v),
                ParameterKind::Bool(v) => Value::Bool(v),
                ParameterKind::Trigger => Value::Trigger(0),
            })
            .collect();
        Self { values }
    }

    /// Sets float parameter `id`; false (nothing set) where it is not a float.
    pub fn set_float(&mut self, id: ParameterId, value: f32) -> bool {
        match self.values.get_mut(id) {
            Some(Value::Float(v)) => {
                *v = value;
                true
            }
            _ => false,
        }
    }

    /// Sets bool parameter `id`; false where it is not a bool.
    pub fn set_bool(&mut self, id: ParameterId, value: bool) -> bool {
        match self.values.get_mut(id) {
            Some(Value::Bool(v)) => {
                *v = value;
                true
            }
            _ => false,
        }
    }

    /// Sets trigger `id`: the next transition that needs it consumes it (and until one
    /// does, it stays set; setting it again before then changes nothing). False where it is
    /// not a trigger.
    pub fn trigger(&mut self, id: ParameterId) -> bool {
        match self.values.get_mut(id) {
            Some(Value::Trigger(n)) => {
                *n = n.wrapping_add(1);
                true
            }
            _ => false,
        }
    }

    /// Float parameter `id`'s value.
    #[must_use]
    pub fn float(&self, id: ParameterId) -> Option<f32> {
        match self.values.get(id) {
            Some(Value::Float(v)) => Some(*v),
            _ => None,
        }
    }

    /// Bool parameter `id`'s value.
    #[must_use]
    pub fn bool(&self, id: ParameterId) -> Option<bool> {
        match self.values.get(id) {
            Some(Value::Bool(v)) => Some(*v),
            _ => None,
        }
    }

    /// How many times trigger `id` has been set.
    pub(super) fn requests(&self, id: ParameterId) -> Option<u32> {
        match self.values.get(id) {
            Some(Value::Trigger(n)) => Some(*n),
            _ => None,
        }
    }
}
