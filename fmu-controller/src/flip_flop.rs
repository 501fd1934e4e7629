//! Flip-flop of the relay-with-sampling mode, NAVWEPS Report 8354 Fig. 6,
//! eqs (35)-(36): each comparator sample (pulse) sets the flip-flop to the
//! pulse's polarity; its output, ±F (30 V in the report), is held until
//! the next sample of the other polarity and feeds the integrator K1/s.
//! Describing function of this ideal relay: 4F/(πA) (the report's eq (36)
//! uses F/A = 300 at its 0.1 V input sensitivity).

use serde::{Deserialize, Serialize};

use crate::phase_comparator::Segment;

/// The flip-flop state: −1, 0 (reset, before the first sample) or +1.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FlipFlop {
    pub state: i8,
}

impl FlipFlop {
    pub fn new() -> Self {
        Self::default()
    }

    /// Resets the flip-flop (output 0).
    pub fn reset(&mut self) {
        self.state = 0;
    }

    /// Turns the comparator's pieces of a step into the flip-flop's output
    /// pieces (in units of F): each pulse sets the state at its leading
    /// edge, inside the step.
    pub fn apply(&mut self, pulses: &[Segment], out: &mut Vec<Segment>) {
        out.clear();
        for seg in pulses {
            if seg.value != 0 {
                self.state = seg.value;
            }
            match out.last_mut() {
                Some(last) if last.value == self.state => last.end = seg.end,
                _ => out.push(Segment {
                    start: seg.start,
                    end: seg.end,
                    value: self.state,
                }),
            }
        }
    }
}
