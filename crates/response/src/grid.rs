//! The steps of the fixed-step methods: the output grid t_k = k Δt split at the road's
//! breakpoints ([`Segments`]) and divided where the road needs shorter steps ([`Pieces`]).

use roverdyn_excitation::RoadInput;

/// The first of the ascending `breakpoints` after t (beyond rounding: a step that landed on
/// one is past it).
pub(crate) fn next_breakpoint(breakpoints: &[f64], t: f64) -> Option<&f64> {
    let threshold = t * (1.0 + 1e-15) + f64::MIN_POSITIVE;
    breakpoints.get(breakpoints.partition_point(|&b| b <= threshold))
}

/// One step of a fixed-step method: from `start` over `h`, ending on output sample `sample`
/// (`None`: it ends on a breakpoint inside the output interval).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Piece {
    pub start: f64,
    pub h: f64,
    pub sample: Option<usize>,
    /// Whether `start` is a breakpoint: the inputs there jump, so values carried over from
    /// the previous step (the left limit) must be evaluated again from the right.
    pub after_breakpoint: bool,
    /// Whether the step ends on a breakpoint (the solver records a [`crate::Knot`] there).
    pub ends_on_breakpoint: bool,
    /// Whether the step is a whole output interval, h = Δt exactly (the solver may use
    /// matrices prepared for Δt).
    pub whole: bool,
}

impl Piece {
    /// Whether the solver records a [`crate::Knot`] at the step's end: on a breakpoint, and
    /// at the end of every step inside an output interval (a bump crossed in several steps:
    /// the energy account then integrates over those steps, not across the bump).
    pub fn knot_at_end(&self) -> bool {
        self.ends_on_breakpoint || self.sample.is_none()
    }

    /// The time the step ends at: an output sample's own k Δt (the unsplit methods'
    /// arithmetic, bit for bit), else start + h.
    pub fn end(&self, dt: f64) -> f64 {
        self.sample.map_or(self.start + self.h, |k| k as f64 * dt)
    }

    /// The step's interval, for one-sided input evaluation.
    pub fn span(&self) -> (f64, f64) {
        (self.start, self.start + self.h)
    }
}

/// Breakpoints closer than this (relative to the output interval) to a step's end are taken
/// as on it: no sliver of a step is made.
const BREAKPOINT_SNAP: f64 = 1e-9;

/// The output grid t_k = k Δt, k = 0..=steps, each output interval split at the breakpoints
/// inside it. Without a breakpoint inside, a segment starts at k Δt with h = Δt exactly (the
/// unsplit method's arithmetic, bit for bit).
///
/// Two kinds of breakpoint: the road's (the inputs jump there: a piece ends on one, and the
/// next starts after one, with the flags the solvers restart and record a knot by) and the
/// equations' own `splits` (a slew's start and end: the coefficients are continuous there and
/// only a higher derivative jumps, so the step is split and nothing restarts).
struct Segments {
    /// Both kinds merged, ascending.
    cuts: Vec<f64>,
    /// Whether each cut is the road's; empty when there are no splits (every cut is).
    road: Vec<bool>,
    cursor: usize,
    dt: f64,
    steps: usize,
    /// Index of the output interval being walked.
    k: usize,
    /// Start of the next piece.
    t: f64,
    /// Whether the current output interval has been split already (`t` is a breakpoint).
    split: bool,
    after_breakpoint: bool,
}

impl Segments {
    fn new(breakpoints: &[f64], splits: &[f64], dt: f64, steps: usize) -> Self {
        let (cuts, road) = if splits.is_empty() {
            (breakpoints.to_vec(), Vec::new())
        } else {
            let mut all: Vec<(f64, bool)> = breakpoints.iter().map(|&b| (b, true)).collect();
            all.extend(splits.iter().map(|&b| (b, false)));
            all.sort_by(|a, b| a.0.total_cmp(&b.0));
            all.into_iter().unzip()
        };
        let mut pieces = Self {
            cuts,
            road,
            cursor: 0,
            dt,
            steps,
            k: 0,
            t: 0.0,
            split: false,
            after_breakpoint: false,
        };
        pieces.after_breakpoint = pieces.skip_to(0.0);
        pieces
    }

    /// Whether cut `i` is the road's. Out of line: looked at only on a cut, it keeps the walk
    /// over the grid (every step of a run) as lean as without splits.
    #[cold]
    #[inline(never)]
    fn is_road(&self, i: usize) -> bool {
        self.road.get(i).copied().unwrap_or(true)
    }

    /// Advances the cursor past breakpoints at or before `t` (within the snap); whether a
    /// road breakpoint was there.
    fn skip_to(&mut self, t: f64) -> bool {
        let mut hit = false;
        while let Some(&b) = self.cuts.get(self.cursor) {
            if b > t + BREAKPOINT_SNAP * self.dt {
                break;
            }
            hit |= b >= t - BREAKPOINT_SNAP * self.dt && self.is_road(self.cursor);
            self.cursor += 1;
        }
        hit
    }
}

impl Iterator for Segments {
    type Item = Piece;

    fn next(&mut self) -> Option<Piece> {
        if self.k >= self.steps {
            return None;
        }
        let grid_start = self.k as f64 * self.dt;
        let end = (self.k + 1) as f64 * self.dt;
        let after_breakpoint = self.after_breakpoint;
        if let Some(&b) = self.cuts.get(self.cursor) {
            if b < end - BREAKPOINT_SNAP * self.dt {
                let start = self.t;
                self.t = b;
                self.split = true;
                self.after_breakpoint = self.skip_to(b);
                return Some(Piece {
                    start,
                    h: b - start,
                    sample: None,
                    after_breakpoint,
                    ends_on_breakpoint: self.after_breakpoint,
                    whole: false,
                });
            }
        }
        let whole = !self.split;
        let (start, h) = if whole {
            (grid_start, self.dt)
        } else {
            (self.t, end - self.t)
        };
        self.k += 1;
        self.t = end;
        self.split = false;
        self.after_breakpoint = self.skip_to(end);
        Some(Piece {
            start,
            h,
            sample: Some(self.k),
            after_breakpoint,
            ends_on_breakpoint: self.after_breakpoint,
            whole,
        })
    }
}

/// Most steps one output interval is divided into for the road's sake: 16 per half-sine bump
/// leaves room for several bumps in one interval, and a bump of 1e-300 m (which the model
/// accepts, whose effect is nil) cannot turn a run into 10⁶ matrix exponentials per step.
const MAX_STEPS_PER_SEGMENT: f64 = 256.0;

/// The steps of a fixed-step method: the [`Segments`] of the output grid, each divided further
/// into equal steps no longer than the road's [`RoadInput::max_step`] there (a bump shorter
/// than Δt is crossed in several steps, not one).
pub(crate) struct Pieces<'b> {
    segments: Segments,
    road: &'b dyn RoadInput,
    /// The segment being divided, the length of its steps and how many remain.
    current: Option<(Piece, f64, usize)>,
    /// Index of the next step within the current segment.
    index: usize,
}

impl<'b> Pieces<'b> {
    /// The steps over `steps` output intervals of `dt`, split at the ascending `breakpoints`
    /// (the road's) and `splits` (the equations', see [`Segments`]) and divided for `road`.
    pub fn new(
        breakpoints: &'b [f64],
        splits: &'b [f64],
        road: &'b dyn RoadInput,
        dt: f64,
        steps: usize,
    ) -> Self {
        Self {
            segments: Segments::new(breakpoints, splits, dt, steps),
            road,
            current: None,
            index: 0,
        }
    }
}

impl Iterator for Pieces<'_> {
    type Item = Piece;

    fn next(&mut self) -> Option<Piece> {
        if self.current.is_none() {
            let segment = self.segments.next()?;
            let limit = self.road.max_step(segment.start, segment.start + segment.h);
            let count = if segment.h > limit {
                (segment.h / limit).ceil().min(MAX_STEPS_PER_SEGMENT) as usize
            } else {
                1
            };
            if count == 1 {
                return Some(segment);
            }
            self.current = Some((segment, segment.h / count as f64, count));
            self.index = 0;
        }
        let (segment, h, count) = self.current?;
        let i = self.index;
        self.index += 1;
        let last = i + 1 == count;
        if last {
            self.current = None;
        }
        let start = segment.start + i as f64 * h;
        Some(Piece {
            start,
            h: if last {
                segment.start + segment.h - start
            } else {
                h
            },
            sample: if last { segment.sample } else { None },
            after_breakpoint: i == 0 && segment.after_breakpoint,
            ends_on_breakpoint: last && segment.ends_on_breakpoint,
            whole: false,
        })
    }
}
