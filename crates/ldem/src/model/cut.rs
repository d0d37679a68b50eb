//! The cut of the sweep into chunks of consecutive nodes and their bars, made once when the
//! model is built, from all its bars: each chunk's nodes and bars, the halo bars that cross
//! into a later chunk (by their upper node), the event tiles, the band (the largest node
//! distance of a bar) and the length of the ring of node forces a chunk needs. No equation
//! of the paper; it fixes the order of summation of the step (`crate::solver`), and it is
//! what lets a process of a run over several hold only the bars of its own chunks
//! (`crate::parallel::held`): everything the layout of the step needs from the other chunks is here,
//! and whether the sweep can be spread over a number of processes.

use crate::error::ModelError;

/// Fewest bars of a chunk of the sweep (a parallel work item with its own partial sums); a
/// chunk spans at least [`BAND_FACTOR`] bands of the numbering too, so that few bars cross
/// into the next chunk.
pub const BAR_CHUNK: usize = 4096;
/// Chunks span at least this many times the bars of one band (the bars within the largest
/// node distance of a bar).
pub const BAND_FACTOR: usize = 16;
/// Bars per event flag: a bar that changes state marks its tile, and only marked tiles are
/// scanned for events.
pub const TILE: usize = 256;
/// Bars between two integrations of the nodes the sweep has passed.
pub const BATCH: usize = 128;

/// One chunk of the cut: nodes `n0..n1`, the bars whose first node is among them (`b0..b1`,
/// in the model's numbering of all bars), their halo slots `halo0..halo1` and their event
/// tiles from `tile0`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CutChunk {
    pub n0: usize,
    pub n1: usize,
    pub b0: usize,
    pub b1: usize,
    pub halo0: usize,
    pub halo1: usize,
    pub tile0: usize,
}

/// The cut of a model's sweep ([`SweepCut::of`]).
#[derive(Clone, Debug, Default)]
pub struct SweepCut {
    /// The chunks, in node order; they partition the nodes and the bars.
    pub chunks: Vec<CutChunk>,
    /// The upper node of each bar that crosses into a later chunk, chunk by chunk, in bar
    /// order (a halo slot each).
    pub halo_nodes: Vec<u32>,
    /// Event tiles of all chunks.
    pub tiles: usize,
    /// The largest node distance of a bar.
    pub band: usize,
    /// Node forces in the ring of each chunk: longer than any stretch of nodes whose forces
    /// are live at once, a power of two.
    pub ring: usize,
}

impl SweepCut {
    /// The cut of the bars `bars` (end nodes, all of a model's, in sweep order: checked) of
    /// a model of `nodes` nodes, into at least `asked` chunks when given
    /// (`solver.sweep_chunks`).
    pub fn of(bars: &[[u32; 2]], nodes: usize, asked: Option<usize>) -> SweepCut {
        let band = check_sweep_order(bars, nodes);
        let (chunks, halo_nodes, tiles) = cut_chunks(bars, nodes, band, asked);
        let ring = ring_length(bars, &chunks);
        SweepCut {
            chunks,
            halo_nodes,
            tiles,
            band,
            ring,
        }
    }

    /// Bars of all chunks.
    pub fn bars(&self) -> usize {
        self.chunks.last().map_or(0, |c| c.b1)
    }

    /// Whether every halo bar reaches into the next chunk only (what the exchange between
    /// processes carries: `solver::exchange`).
    pub fn reach_next_only(&self) -> bool {
        self.chunks.windows(2).all(|w| {
            self.halo_nodes[w[0].halo0..w[0].halo1]
                .iter()
                .all(|&c| (c as usize) < w[1].n1)
        })
    }

    /// Whether the sweep can be spread over `size` processes: a chunk for each at least, and
    /// halo bars that reach into the next chunk only.
    pub fn check_ranks(&self, size: usize) -> Result<(), ModelError> {
        let chunks = self.chunks.len();
        if size > chunks {
            let (bars, finest) = (self.bars(), self.bars().div_ceil(BAR_CHUNK));
            let finer = if finest > chunks {
                format!(
                    ", or cut it finer with solver.sweep_chunks (up to {finest} chunks for its \
                     {bars} bars: at most one per {BAR_CHUNK})"
                )
            } else {
                format!(
                    "; its {bars} bars cannot be cut finer (solver.sweep_chunks makes at most \
                     one chunk per {BAR_CHUNK} bars)"
                )
            };
            return Err(ModelError::invalid(
                "mpirun -n",
                format!(
                    "{size} processes for a model whose sweep is cut into {chunks} chunks: use \
                     at most {chunks} (a process sweeps whole chunks){finer}"
                ),
            ));
        }
        if size > 1 && !self.reach_next_only() {
            return Err(ModelError::invalid(
                "mpirun -n",
                "this model's sweep has a bar that reaches past the next chunk, which the \
                 exchange between processes does not carry: ask for fewer solver.sweep_chunks, \
                 or run it on one process",
            ));
        }
        Ok(())
    }

    /// The bars of the chunks `c`.
    pub fn bars_of(&self, c: std::ops::Range<usize>) -> std::ops::Range<usize> {
        match (self.chunks.get(c.start), c.end.checked_sub(1)) {
            (Some(first), Some(last)) if !c.is_empty() => first.b0..self.chunks[last].b1,
            _ => 0..0,
        }
    }
}

/// Checks the sweep's order of the bars (by first node, each bar's second node after its
/// first) and returns the band, the largest node distance of a bar.
fn check_sweep_order(bars: &[[u32; 2]], nn: usize) -> usize {
    assert!(
        nn < u32::MAX as usize && bars.len() < u32::MAX as usize,
        "too large a model"
    );
    let mut prev = 0u32;
    let mut band = 0usize;
    for &[a, c] in bars {
        assert!(
            a < c && (c as usize) < nn && a >= prev,
            "bars not in sweep order"
        );
        prev = a;
        band = band.max((c - a) as usize);
    }
    band
}

/// The first bar of each node, and one past the last node's (bars by first node).
fn first_bars(bars: &[[u32; 2]], nn: usize) -> Vec<usize> {
    let mut first_bar = vec![0usize; nn + 1];
    for &[a, _] in bars {
        first_bar[a as usize + 1] += 1;
    }
    for n in 0..nn {
        first_bar[n + 1] += first_bar[n];
    }
    first_bar
}

/// The number of chunks: at least [`BAR_CHUNK`] bars and [`BAND_FACTOR`] bands each; a
/// multiple of 4 when there are several, for an even split on 1, 2 or 4 threads; more if the
/// deck asks (`solver.sweep_chunks`, for more processes), of `BAR_CHUNK` bars at least.
fn chunk_count(nb: usize, nn: usize, band: usize, asked: Option<usize>) -> usize {
    let band_bars = band * nb / nn.max(1);
    let target = BAR_CHUNK.max(BAND_FACTOR * band_bars);
    let mut nchunks = nb.div_ceil(target).max(1);
    if nchunks > 1 {
        nchunks = nchunks.next_multiple_of(4).min(nb.div_ceil(BAR_CHUNK));
    }
    if let Some(asked) = asked {
        nchunks = nchunks.max(asked.min(nb.div_ceil(BAR_CHUNK)));
    }
    nchunks
}

/// Cuts the nodes into chunks of about equal numbers of bars ([`chunk_count`]); returns the
/// chunks, the halo nodes and the number of event tiles.
fn cut_chunks(
    bars: &[[u32; 2]],
    nn: usize,
    band: usize,
    asked: Option<usize>,
) -> (Vec<CutChunk>, Vec<u32>, usize) {
    let nb = bars.len();
    let first_bar = first_bars(bars, nn);
    let nchunks = chunk_count(nb, nn, band, asked);
    let per_chunk = nb.div_ceil(nchunks).max(1);
    let mut chunks = Vec::with_capacity(nchunks);
    let (mut n0, mut halo0, mut tile0) = (0usize, 0usize, 0usize);
    let mut halo_nodes = Vec::new();
    while n0 < nn {
        let b0 = first_bar[n0];
        let mut n1 = n0 + 1;
        while n1 < nn && first_bar[n1] < b0 + per_chunk {
            n1 += 1;
        }
        if chunks.len() + 1 == nchunks {
            n1 = nn;
        }
        let b1 = first_bar[n1];
        for &[_, c] in &bars[b0..b1] {
            if c as usize >= n1 {
                halo_nodes.push(c);
            }
        }
        chunks.push(CutChunk {
            n0,
            n1,
            b0,
            b1,
            halo0,
            halo1: halo_nodes.len(),
            tile0,
        });
        halo0 = halo_nodes.len();
        tile0 += (b1 - b0).div_ceil(TILE);
        n0 = n1;
    }
    (chunks, halo_nodes, tile0)
}

/// The length of each chunk's ring of node forces. A node's slot is live from its first bar
/// in the sweep to its integration at the end of a batch; the ring is longer than the longest
/// such stretch of nodes.
fn ring_length(bars: &[[u32; 2]], chunks: &[CutChunk]) -> usize {
    let mut span = 1usize;
    for ch in chunks {
        let mut next = ch.n0;
        let mut j = ch.b0;
        while j < ch.b1 {
            let end = (j + BATCH).min(ch.b1);
            let a_next = if end < ch.b1 {
                bars[end][0] as usize
            } else {
                ch.n1
            };
            let mut top = a_next.max(next + 1) - 1;
            for &[_, c] in &bars[j..end] {
                if (c as usize) < ch.n1 {
                    top = top.max(c as usize);
                }
            }
            span = span.max(top + 1 - next);
            next = a_next;
            j = end;
        }
    }
    (span + 1).next_power_of_two()
}
