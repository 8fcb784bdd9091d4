//! The search of a motion-matching database: each frame a vector of features, normalised
//! per group by its spread and weighted, and the nearest searchable frame to a query found
//! either by brute force or through bounding boxes over runs of frames (Holden et al.,
//! "Learned Motion Matching", 2020), with the same answer.

use std::ops::Range;

/// Frames a small bounding box spans.
pub const SMALL_BOX: usize = 16;
/// Frames a large bounding box spans (a whole number of small ones).
pub const LARGE_BOX: usize = 64;

/// A group of consecutive feature dimensions normalised together (a foot's position, the
/// future trajectory's positions) and its weight in the distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FeatureGroup {
    /// How many dimensions it has.
    pub dims: usize,
    /// Its weight: each of its dimensions is divided by the group's spread and multiplied
    /// by this.
    pub weight: f32,
}

/// Why a database could not be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DatabaseError {
    /// The features are not a whole number of frames of the groups' width.
    #[error("{values} feature values are not a whole number of frames of {dims} dimensions")]
    Shape {
        /// The values given.
        values: usize,
        /// The dimensions a frame has.
        dims: usize,
    },
    /// The searchable flags are not one a frame.
    #[error("{flags} searchable flags for {frames} frames")]
    Flags {
        /// The flags given.
        flags: usize,
        /// The frames.
        frames: usize,
    },
    /// A feature value is not finite.
    #[error("frame {frame}, dimension {dim}: the feature {value} is not finite")]
    NonFinite {
        /// The frame.
        frame: usize,
        /// The dimension.
        dim: usize,
        /// The value.
        value: f32,
    },
}

/// Frames' features, normalised and weighted, with the boxes that bound them.
#[derive(Clone, Debug, PartialEq)]
pub struct FeatureDatabase {
    dims: usize,
    frames: usize,
    /// Frame-major: frame f's dimension d at `f * dims + d`, normalised.
    features: Vec<f32>,
    mean: Vec<f32>,
    /// Per dimension: the group's weight over its spread.
    scale: Vec<f32>,
    searchable: Vec<bool>,
    /// Per box, `dims` minima then `dims` maxima over its searchable frames (empty boxes
    /// hold +∞ and −∞, so that no query comes near them).
    small: Vec<f32>,
    large: Vec<f32>,
}

impl FeatureDatabase {
    /// Builds a database from raw features (`frames × Σ dims`, frame-major), its groups,
    /// and which frames a search may return (not those near a clip's end or in a range the
    /// author excluded). Each dimension has its mean taken off; each group is divided by
    /// its spread, the root of the mean over its dimensions of their variances (so a group
    /// counts by its weight whatever its units), then multiplied by its weight. A group that
    /// does not vary keeps a spread of 1.
    ///
    /// # Errors
    /// [`DatabaseError`] for features of another shape, flags of another count, or a value
    /// that is not finite (naming its frame and dimension).
    pub fn new(
        raw: &[f32],
        groups: &[FeatureGroup],
        searchable: &[bool],
    ) -> Result<Self, DatabaseError> {
        let dims: usize = groups.iter().map(|g| g.dims).sum();
        if dims == 0 || !raw.len().is_multiple_of(dims) {
            return Err(DatabaseError::Shape {
                values: raw.len(),
                dims,
            });
        }
        let frames = raw.len() / dims;
        if searchable.len() != frames {
            return Err(DatabaseError::Flags {
                flags: searchable.len(),
                frames,
            });
        }
        if let Some(i) = raw.iter().position(|v| !v.is_finite()) {
            return Err(DatabaseError::NonFinite {
                frame: i / dims,
                dim: i % dims,
                value: raw[i],
            });
        }
        let count = frames.max(1) as f64;
        let mut mean = vec![0.0f64; dims];
        for frame in raw.chunks_exact(dims) {
            for (m, &v) in mean.iter_mut().zip(frame) {
                *m += f64::from(v) / count;
            }
        }
        let mut variance = vec![0.0f64; dims];
        for frame in raw.chunks_exact(dims) {
            for ((s, &v), m) in variance.iter_mut().zip(frame).zip(&mean) {
                *s += (f64::from(v) - m).powi(2) / count;
            }
        }
        let mut scale = Vec::with_capacity(dims);
        let mut start = 0;
        for group in groups {
            let range = start..start + group.dims;
            let spread =
                (variance[range.clone()].iter().sum::<f64>() / group.dims.max(1) as f64).sqrt();
            let spread = if spread > 1e-12 { spread } else { 1.0 };
            scale.extend(range.map(|_| (f64::from(group.weight) / spread) as f32));
            start += group.dims;
        }
        let mean: Vec<f32> = mean.into_iter().map(|m| m as f32).collect();
        let mut features = vec![0.0; raw.len()];
        for (out, frame) in features.chunks_exact_mut(dims).zip(raw.chunks_exact(dims)) {
            normalise(frame, &mean, &scale, out);
        }
        let mut database = Self {
            dims,
            frames,
            features,
            mean,
            scale,
            searchable: searchable.to_vec(),
            small: Vec::new(),
            large: Vec::new(),
        };
        database.small = database.boxes(SMALL_BOX);
        database.large = database.boxes(LARGE_BOX);
        Ok(database)
    }

    /// The number of frames.
    #[must_use]
    pub fn len(&self) -> usize {
        self.frames
    }

    /// Whether it has no frames.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.frames == 0
    }

    /// The dimensions of a frame (and a query).
    #[must_use]
    pub fn dims(&self) -> usize {
        self.dims
    }

    /// Frame `frame`'s normalised features.
    #[must_use]
    pub fn frame(&self, frame: usize) -> &[f32] {
        &self.features[frame * self.dims..(frame + 1) * self.dims]
    }

    /// Whether a search may return `frame`.
    #[must_use]
    pub fn is_searchable(&self, frame: usize) -> bool {
        self.searchable.get(frame).copied().unwrap_or(false)
    }

    /// Bytes the database holds (features, boxes, normalisation, flags).
    #[must_use]
    pub fn memory_bytes(&self) -> usize {
        let floats = self.features.len()
            + self.mean.len()
            + self.scale.len()
            + self.small.len()
            + self.large.len();
        floats * std::mem::size_of::<f32>() + self.searchable.len()
    }

    /// Writes `raw` (a frame's features as measured) normalised as the database's frames
    /// are into `out`. Contract: both are [`dims`](Self::dims) long. No allocation.
    pub fn normalise_query(&self, raw: &[f32], out: &mut [f32]) {
        normalise(raw, &self.mean, &self.scale, out);
    }

    /// The searchable frame nearest `query` (normalised), by squared Euclidean distance,
    /// and that distance, looking at every frame; the lowest frame of equal distance wins.
    /// `None` with no searchable frame. No allocation.
    #[must_use]
    pub fn search_brute(&self, query: &[f32]) -> Option<(usize, f32)> {
        let mut best: Option<(usize, f32)> = None;
        for frame in (0..self.frames).filter(|&f| self.searchable[f]) {
            let d = distance(self.frame(frame), query, f32::INFINITY);
            if best.is_none_or(|(_, b)| d < b) {
                best = Some((frame, d));
            }
        }
        best
    }

    /// [`search_brute`](Self::search_brute)'s answer, exactly, skipping every box of
    /// frames whose nearest point to the query is no nearer than the best frame found so
    /// far (large boxes of [`LARGE_BOX`] frames, then small ones of [`SMALL_BOX`]), and
    /// stopping each frame's sum once it passes the best. Exact in floating point too: a
    /// box's bound is summed term by term from terms no larger than any of its frames',
    /// in the same order. No allocation.
    #[must_use]
    pub fn search(&self, query: &[f32]) -> Option<(usize, f32)> {
        let mut best: Option<(usize, f32)> = None;
        let bound = |best: Option<(usize, f32)>| best.map_or(f32::INFINITY, |(_, b)| b);
        for large in 0..self.frames.div_ceil(LARGE_BOX) {
            if box_distance(&self.large, large, self.dims, query, bound(best)) >= bound(best) {
                continue;
            }
            let smalls = large * (LARGE_BOX / SMALL_BOX)
                ..((large + 1) * (LARGE_BOX / SMALL_BOX)).min(self.frames.div_ceil(SMALL_BOX));
            for small in smalls {
                if box_distance(&self.small, small, self.dims, query, bound(best)) >= bound(best) {
                    continue;
                }
                for frame in self.box_frames(small, SMALL_BOX) {
                    if !self.searchable[frame] {
                        continue;
                    }
                    let d = distance(self.frame(frame), query, bound(best));
                    if d < bound(best) {
                        best = Some((frame, d));
                    }
                }
            }
        }
        best
    }

    fn box_frames(&self, index: usize, size: usize) -> Range<usize> {
        index * size..((index + 1) * size).min(self.frames)
    }

    /// Per box of `size` frames: the minima, then the maxima, of its searchable frames.
    fn boxes(&self, size: usize) -> Vec<f32> {
        let count = self.frames.div_ceil(size);
        let mut out = Vec::with_capacity(count * 2 * self.dims);
        for index in 0..count {
            let mut low = vec![f32::INFINITY; self.dims];
            let mut high = vec![f32::NEG_INFINITY; self.dims];
            for frame in self.box_frames(index, size).filter(|&f| self.searchable[f]) {
                for (d, &v) in self.frame(frame).iter().enumerate() {
                    low[d] = low[d].min(v);
                    high[d] = high[d].max(v);
                }
            }
            out.extend_from_slice(&low);
            out.extend_from_slice(&high);
        }
        out
    }
}

/// (x − mean) · scale, per dimension.
fn normalise(raw: &[f32], mean: &[f32], scale: &[f32], out: &mut [f32]) {
    for (((o, &x), &m), &s) in out.iter_mut().zip(raw).zip(mean).zip(scale) {
        *o = (x - m) * s;
    }
}

/// The squared distance from `a` to `b`, summed in order, stopped as soon as it reaches
/// `stop` (then it is at least `stop`).
fn distance(a: &[f32], b: &[f32], stop: f32) -> f32 {
    let mut sum = 0.0;
    for (x, y) in a.iter().zip(b) {
        sum += (x - y) * (x - y);
        if sum >= stop {
            return sum;
        }
    }
    sum
}

/// The squared distance from `query` to box `index` of `boxes` (its nearest point), summed
/// in the same order as [`distance`], stopped at `stop`. An empty box is infinitely far.
fn box_distance(boxes: &[f32], index: usize, dims: usize, query: &[f32], stop: f32) -> f32 {
    let at = index * 2 * dims;
    let (low, high) = (&boxes[at..at + dims], &boxes[at + dims..at + 2 * dims]);
    let mut sum = 0.0;
    for ((&q, &lo), &hi) in query.iter().zip(low).zip(high) {
        if lo > hi {
            return f32::INFINITY;
        }
        let nearest = q.clamp(lo, hi);
        sum += (q - nearest) * (q - nearest);
        if sum >= stop {
            return sum;
        }
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const GROUPS: [FeatureGroup; 3] = [
        FeatureGroup {
            dims: 3,
            weight: 1.0,
        },
        FeatureGroup {
            dims: 2,
            weight: 0.5,
        },
        FeatureGroup {
            dims: 4,
            weight: 2.0,
        },
    ];

    #[test]
    fn groups_are_normalised_by_their_spread_and_weighted() {
        // Two frames: dimension 0 is ±1 (spread 1), dimension 1 is ±10 (spread 10): one
        // group each, weights 1 and 3.
        let raw = [1.0, 10.0, -1.0, -10.0];
        let groups = [
            FeatureGroup {
                dims: 1,
                weight: 1.0,
            },
            FeatureGroup {
                dims: 1,
                weight: 3.0,
            },
        ];
        let db = FeatureDatabase::new(&raw, &groups, &[true, true]).unwrap();
        assert_eq!(db.frame(0), &[1.0, 3.0]);
        assert_eq!(db.frame(1), &[-1.0, -3.0]);
        let mut q = [0.0; 2];
        db.normalise_query(&[0.5, 0.0], &mut q);
        assert_eq!(q, [0.5, 0.0]);
        assert_eq!(db.search_brute(&q), Some((0, 0.25 + 9.0)));
    }

    #[test]
    fn unsearchable_frames_are_never_returned_and_bad_input_is_named() {
        let raw = [0.0, 0.0, 5.0, 5.0, 9.0, 9.0];
        let groups = [FeatureGroup {
            dims: 2,
            weight: 1.0,
        }];
        let db = FeatureDatabase::new(&raw, &groups, &[true, false, true]).unwrap();
        let mut q = [0.0; 2];
        db.normalise_query(&[5.0, 5.0], &mut q);
        assert_ne!(db.search(&q).unwrap().0, 1);
        assert_eq!(db.search(&q), db.search_brute(&q));
        let none = FeatureDatabase::new(&raw, &groups, &[false; 3]).unwrap();
        assert_eq!(none.search(&q), None);
        assert!(matches!(
            FeatureDatabase::new(&raw[..5], &groups, &[true; 2]),
            Err(DatabaseError::Shape { values: 5, dims: 2 })
        ));
        let mut nan = raw;
        nan[3] = f32::NAN;
        assert!(matches!(
            FeatureDatabase::new(&nan, &groups, &[true; 3]),
            Err(DatabaseError::NonFinite {
                frame: 1,
                dim: 1,
                ..
            })
        ));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Random walks (so that boxes are tight, as motion's frames are), random
        /// exclusions, random queries: the boxes' search is the brute force's, exactly.
        #[test]
        fn the_boxes_find_what_brute_force_finds(
            frames in 1usize..700,
            seed in any::<u64>(),
            queries in proptest::collection::vec(proptest::collection::vec(-3.0f32..3.0, 9), 1..8),
        ) {
            let mut s = seed | 1;
            let mut next = move || {
                s ^= s << 13; s ^= s >> 7; s ^= s << 17;
                (s >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
            };
            let mut raw = Vec::with_capacity(frames * 9);
            let mut at = [0.0f32; 9];
            let mut searchable = Vec::with_capacity(frames);
            for _ in 0..frames {
                for a in &mut at {
                    *a += next() * 0.2;
                }
                raw.extend_from_slice(&at);
                searchable.push(next() > -0.6);
            }
            let db = FeatureDatabase::new(&raw, &GROUPS, &searchable).unwrap();
            for query in &queries {
                let mut q = [0.0; 9];
                db.normalise_query(query, &mut q);
                prop_assert_eq!(db.search(&q), db.search_brute(&q));
            }
            // A query that is a frame of the database finds a frame at distance 0.
            if let Some(f) = (0..frames).find(|&f| searchable[f]) {
                let q = db.frame(f).to_vec();
                let found = db.search(&q).unwrap();
                prop_assert_eq!(found.1, 0.0);
            }
        }
    }
}
