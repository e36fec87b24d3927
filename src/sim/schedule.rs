//! When each step's moments fall among a trajectory's samples, in sample
//! order. An execution asks for the moments of sample i as it reaches it and
//! keeps what is under way (hands holding, transfers in the air) itself, so
//! that its work per sample does not grow with the number of steps.

use std::ops::Range;

/// Sample indices of a step's moments (trajectory sample = round(t / dt)).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Marks {
    /// The hand (0 left, 1 right) of the step's arm; `None` for an arm without a hand.
    pub side: Option<usize>,
    /// The step's part wakes (it waited asleep at its start pose till then).
    pub wake: usize,
    /// The transfer: start and end.
    pub transfer: (usize, usize),
    /// The insertion (the straight line into the assembly): start and end.
    pub insert: (usize, usize),
    /// The retreat after the release: start and end (`Released` at its end).
    pub retreat: (usize, usize),
    /// From the grasp to the release: the hand squeezes (end excluded).
    pub held: (usize, usize),
    /// The end of the step.
    pub settled: usize,
    /// In a handover step, the giver's moments.
    pub giver: Option<GiverMarks>,
}

/// Sample indices of the giver's moments in a handover step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GiverMarks {
    /// The giver's hand (0 left, 1 right).
    pub side: Option<usize>,
    /// From its grasp at the pick to its handoff: its hand squeezes (end excluded).
    pub held: (usize, usize),
    /// Its pass to the handover pose: start and end (its slip is measured over it).
    pub pass: (usize, usize),
    /// The end of its retreat after the handoff.
    pub retreat_end: usize,
}

/// What happens to a step at a sample. A step's moments at the same sample
/// come in this order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Moment {
    /// Its part wakes: it takes part in the simulation from this sample on.
    Wakes,
    /// Its hand starts squeezing (from this sample on).
    HoldStarts,
    /// Its hand stops squeezing (from this sample on).
    HoldEnds,
    /// A handover's giver starts squeezing (from this sample on).
    GiverHoldStarts,
    /// The giver stops squeezing (from this sample on): the handoff.
    GiverHoldEnds,
    /// The giver's pass to the handover pose starts: its grip is measured.
    PassStarts,
    /// The pass ends: the giver's slip is measured.
    PassEnds,
    /// The transfer starts: the grip is measured.
    TransferStarts,
    /// The transfer ends (a sample after it started): the slip is measured.
    TransferEnds,
    /// The insertion starts: the placed parts and the grasp are observed,
    /// and the compliant, corrected insertion takes over the arm.
    InsertStarts,
    /// The retreat has ended: the part's pose after release is taken.
    Released,
    /// The step has ended: its verdict.
    Settled,
}

/// One moment of one step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Scheduled {
    /// The sample it happens at.
    pub sample: usize,
    /// The step (index into the plan's steps).
    pub step: usize,
    /// What happens.
    pub moment: Moment,
}

/// Every step's moments sorted by sample, then step, then [`Moment`] order.
#[derive(Debug, Clone)]
pub struct Schedule {
    events: Vec<Scheduled>,
    /// The first event not yet handed out.
    next: usize,
}

impl Schedule {
    /// The schedule of `marks` (one per step).
    pub fn new(marks: &[Marks]) -> Schedule {
        let mut events = Vec::with_capacity(marks.len() * 8);
        for (step, m) in marks.iter().enumerate() {
            let mut add = |sample: usize, moment: Moment| events.push(Scheduled { sample, step, moment });
            add(m.wake, Moment::Wakes);
            // An empty hold changes nothing: it is left out.
            if m.side.is_some() && m.held.0 < m.held.1 {
                add(m.held.0, Moment::HoldStarts);
                add(m.held.1, Moment::HoldEnds);
            }
            if let Some(g) = m.giver.filter(|g| g.side.is_some() && g.held.0 < g.held.1) {
                add(g.held.0, Moment::GiverHoldStarts);
                add(g.held.1, Moment::GiverHoldEnds);
                if g.pass.1 > g.pass.0 {
                    add(g.pass.0, Moment::PassStarts);
                    add(g.pass.1, Moment::PassEnds);
                }
            }
            add(m.transfer.0, Moment::TransferStarts);
            // A transfer within one sample has no end to measure a slip at.
            if m.transfer.1 > m.transfer.0 {
                add(m.transfer.1, Moment::TransferEnds);
            }
            add(m.insert.0, Moment::InsertStarts);
            add(m.retreat.1, Moment::Released);
            add(m.settled, Moment::Settled);
        }
        events.sort_by_key(|e| (e.sample, e.step, e.moment));
        Schedule { events, next: 0 }
    }

    /// The indices (for [`Schedule::event`]) of the moments at sample `i`.
    /// Samples are asked for in increasing order; moments of samples skipped
    /// over are dropped.
    pub fn at(&mut self, i: usize) -> Range<usize> {
        while self.next < self.events.len() && self.events[self.next].sample < i {
            self.next += 1;
        }
        let start = self.next;
        while self.next < self.events.len() && self.events[self.next].sample == i {
            self.next += 1;
        }
        start..self.next
    }

    /// Moment `k` of the schedule.
    pub fn event(&self, k: usize) -> Scheduled {
        self.events[k]
    }
}
