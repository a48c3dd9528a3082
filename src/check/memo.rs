//! Verdicts remembered by (quantity, answer text): a class writes the same few answers many
//! times, and grading is a pure function of the two for one checker, so a batch grades each
//! distinct answer once. Bounded: short answers only, a fixed number per shard.

use super::AnswerResult;
use std::collections::HashMap;
use std::sync::Mutex;

const SHARDS: usize = 16;
/// Most answers remembered per shard.
const PER_SHARD: usize = 4096;
/// Longest answer remembered, in bytes.
const LONGEST: usize = 256;

type Shard = Mutex<HashMap<(String, String), AnswerResult>>;

/// The remembered verdicts.
pub(super) struct Memo {
    shards: Vec<Shard>,
}

impl Memo {
    pub(super) fn new() -> Memo {
        Memo {
            shards: (0..SHARDS).map(|_| Mutex::new(HashMap::new())).collect(),
        }
    }

    fn shard(&self, name: &str, answer: &str) -> Option<&Shard> {
        // a long answer is not kept; a plain number grades faster than it is looked up
        let number = answer.len() <= 24
            && answer
                .bytes()
                .all(|b| b.is_ascii_digit() || b".+-eE ".contains(&b));
        if answer.len() > LONGEST || number {
            return None;
        }
        // FNV-1a over both: which shard, not the map's hash
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in name.bytes().chain([0]).chain(answer.bytes()) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        self.shards.get((h % SHARDS as u64) as usize)
    }

    /// The verdict on `answer` for `name`, from memory or from `grade` (then remembered).
    pub(super) fn get_or(
        &self,
        name: &str,
        answer: &str,
        grade: impl FnOnce() -> AnswerResult,
    ) -> AnswerResult {
        let Some(shard) = self.shard(name, answer) else {
            return grade();
        };
        let key = (name.to_string(), answer.to_string());
        if let Ok(m) = shard.lock() {
            if let Some(r) = m.get(&key) {
                return r.clone();
            }
        }
        let r = grade();
        if let Ok(mut m) = shard.lock() {
            if m.len() < PER_SHARD {
                m.insert(key, r.clone());
            }
        }
        r
    }
}

impl Clone for Memo {
    fn clone(&self) -> Memo {
        Memo::new()
    }
}

impl std::fmt::Debug for Memo {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("Memo")
    }
}
