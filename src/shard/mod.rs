//! Sharded studies on a batch scheduler: `tirelab study FILE --shard I/N` runs
//! only shard I of N of a study's independent items and journals them in its own folder;
//! `tirelab merge DIR... --out DIR` checks that the shards are one study's, complete and
//! disjoint, and writes the outputs of an unsharded run.
//!
//! * Items: a parametric study's (configuration, speed) runs and each configuration's EN 13059
//!   run ([`crate::study::run::Job`]); an optimisation study's reference truck (its sweep,
//!   EN 13059 run and stability table) and each of its runs (one optimiser and seed, whole:
//!   an optimisation is sequential). Each has a canonical key naming it, not its place in the
//!   file (`speed|lin 5000|3`, `en13059|lin 5000`, `reference`, `run|cma`).
//!   A sensitivity analysis (`tirelab sensitivity STUDY --shard I/N`, [`Target::Sensitivity`])
//!   shards its sample blocks: fixed-size blocks of the Saltelli or Morris design
//!   ([`crate::sensitivity::Design::blocks`]: `rows|0-3`, `trajectory|5`), each journaled with
//!   the value of every point.
//! * Dealing: the items are sorted by a stable 64-bit hash of their key ([`key_hash`]: FNV-1a
//!   64, then the MurmurHash3 finaliser so that the low bits mix; fixed constants, the same on
//!   every machine and build) and dealt round-robin: shard I gets ranks I, I + N, I + 2N...
//!   Shards differ by at most one item, and a configuration's speeds spread over the shards.
//! * Numbering: I is 0-based, 0 <= I < N, as Kubernetes' `JOB_COMPLETION_INDEX`; a Slurm array
//!   task is shard `(SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN) / SLURM_ARRAY_TASK_STEP`
//!   of `SLURM_ARRAY_TASK_COUNT`, so `--array=0-6` and `--array=1-7` both give shards 0..7.
//! * Journal: `DIR/shard.jsonl`, a header (the study, the shard, the simulation settings, an
//!   analysis's options, and every input by content, [`ShardHeader::inputs`], summed up in [`ShardHeader::fingerprint`])
//!   then one line per finished item, flushed as it ends. A rerun of a shard reads it back and
//!   runs only the items not journaled yet (a killed shard, a requeued task); a journal of other
//!   inputs is refused, naming what changed. Floats are written shortest-round-trip and read
//!   back exactly (serde_json `float_roundtrip`), so a merge assembles the very bits a whole run
//!   would have.
//! * Merge: the outputs of an unsharded run (`results.json`, CSVs, figures, report; an
//!   optimisation's journals and tire files; a sensitivity analysis's `sensitivity.json` and
//!   chart), through the same assembly as a whole run ([`crate::study::run::assemble`],
//!   [`crate::study::optimise::assemble`], [`crate::sensitivity::problem::Prepared::report`]). `results.json`
//!   differs only in its timing: `timing` (the merge's own wall time and threads) and, for an
//!   optimisation, each run's `wall_time_s` (measured by its shard); `sensitivity.json` has no
//!   timing and is byte-identical.
//!
//! The files, one way: which shard and which of its items (`plan.rs`: [`Shard`] from the flags
//! or the scheduler's environment, [`Target`], [`items`], [`deal`]), the shard journal
//! (`journal.rs`: [`ShardHeader`], [`ShardEntry`], [`read_journal`]), running a shard
//! (`run.rs`: [`run_shard`]) and merging shard folders (`merge.rs`: [`merge`]).

mod journal;
mod merge;
mod plan;
mod run;

pub use journal::{
    header, inputs, read_journal, ItemOut, ShardEntry, ShardHeader, ShardJournal, SHARD_FILE,
    SHARD_FORMAT,
};
pub use merge::{merge, Merged};
pub use plan::{count, deal, items, key_hash, Shard, Target, Work};
pub use run::{run_shard, ShardRun};
