//! The journal of finished chunks: a line `chunk <c> <sha256>` per chunk whose file is in
//! place, on the store's append-only [`Journal`].

use crate::dir::chunk_path;
use crate::plan::sha256_hex;
use crate::SweepError;
use oaca_store::Journal;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The journal of a sweep's directory.
pub struct ChunkJournal {
    journal: Journal,
    /// The chunks of the journal's whole lines, with their files' hashes.
    lines: BTreeMap<u64, String>,
}

impl ChunkJournal {
    /// Opens (or creates) the journal, dropping a last line a kill left half written.
    pub fn open(path: &Path) -> Result<Self, SweepError> {
        let (journal, text) = Journal::open(path)?;
        let mut lines = BTreeMap::new();
        // A line that is not a journal line (what a power loss can leave) counts for
        // nothing: its chunk runs again.
        for line in &text {
            if let ["chunk", c, hash] = line.split(' ').collect::<Vec<_>>().as_slice() {
                if let (Ok(c), 64) = (c.parse::<u64>(), hash.len()) {
                    lines.insert(c, hash.to_string());
                }
            }
        }
        Ok(Self { journal, lines })
    }

    /// The chunks below `chunks` whose file is in place with the journal's hash.
    pub fn done(&self, dir: &Path, chunks: u64) -> BTreeSet<u64> {
        let mut done = BTreeSet::new();
        for (&c, hash) in self.lines.range(..chunks) {
            match std::fs::read(chunk_path(dir, c)) {
                Ok(bytes) if sha256_hex(&bytes) == *hash => {
                    done.insert(c);
                }
                _ => {}
            }
        }
        done
    }

    /// Records chunk `c` as done, with its file's bytes, once the file is in place.
    pub fn commit(&mut self, c: u64, bytes: &[u8]) -> Result<(), SweepError> {
        let line = format!("chunk {c} {}", sha256_hex(bytes));
        Ok(self.journal.append(&line)?)
    }
}
