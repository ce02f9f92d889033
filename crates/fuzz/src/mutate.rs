//! Mutations of a seed file: bit flips, byte sets, cuts, inserts,
//! duplicated ranges and edits aimed at length fields (an MCAP record's or
//! chunk's sizes; a number in a text file), drawn from a seeded generator so
//! that a seed and an execution number give the same input again.

use mcap::records::op;

/// SplitMix64: small, fast and good enough to pick mutations.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A generator for execution `exec` of a run seeded with `seed`.
    pub fn new(seed: u64, exec: u64) -> Self {
        let mut r = Rng(seed ^ exec.wrapping_mul(0x9E37_79B9_7F4A_7C15));
        r.bits();
        r
    }

    /// The next 64 random bits.
    pub fn bits(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A number in `0..n` (0 if `n` is 0).
    pub fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.bits() % n as u64) as usize
        }
    }
}

/// The offsets of the 8-byte length fields of an MCAP file's top-level
/// records, and of each chunk's uncompressed and compressed sizes.
fn mcap_length_fields(data: &[u8]) -> Vec<usize> {
    let mut out = Vec::new();
    if data.len() < 8 || data[..8] != *mcap::MAGIC {
        return out;
    }
    let mut at = 8usize;
    while at + 9 <= data.len() {
        out.push(at + 1);
        let len = u64::from_le_bytes(data[at + 1..at + 9].try_into().unwrap_or([0; 8]));
        if data[at] == op::CHUNK && at + 9 + 32 <= data.len() {
            out.push(at + 9 + 16);
            let name =
                u32::from_le_bytes(data[at + 9 + 28..at + 9 + 32].try_into().unwrap_or([0; 4]));
            out.push(at + 9 + 32 + name as usize);
        }
        let Some(next) = usize::try_from(len)
            .ok()
            .and_then(|l| (at + 9).checked_add(l))
        else {
            break;
        };
        at = next;
    }
    out.retain(|&o| o + 8 <= data.len());
    out
}

/// Values a damaged number in a text file might take.
const ODD_NUMBERS: [&str; 9] = [
    "0",
    "-1",
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "99999999999999999999",
    "1e-320",
    "4294967296",
];

/// Replaces the length field or number at a random place.
fn length_edit(d: &mut Vec<u8>, rng: &mut Rng) {
    let fields = mcap_length_fields(d);
    if !fields.is_empty() {
        let at = fields[rng.below(fields.len())];
        match rng.below(3) {
            0 => d[at + rng.below(8)] = rng.bits() as u8,
            1 => d[at..at + 8].copy_from_slice(&rng.bits().to_le_bytes()),
            _ => {
                let v = u64::from_le_bytes(d[at..at + 8].try_into().unwrap_or([0; 8]));
                let v = v.wrapping_add(rng.below(64) as u64).wrapping_sub(32);
                d[at..at + 8].copy_from_slice(&v.to_le_bytes());
            }
        }
        return;
    }
    let digits: Vec<usize> = (0..d.len()).filter(|&i| d[i].is_ascii_digit()).collect();
    if digits.is_empty() {
        return;
    }
    let start = digits[rng.below(digits.len())];
    let mut end = start;
    while end < d.len() && (d[end].is_ascii_digit() || d[end] == b'.') {
        end += 1;
    }
    let with = ODD_NUMBERS[rng.below(ODD_NUMBERS.len())].as_bytes();
    d.splice(start..end, with.iter().copied());
}

/// One to four mutations of `seed`.
pub fn mutate(seed: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut d = seed.to_vec();
    for _ in 0..1 + rng.below(4) {
        if d.is_empty() {
            d.push(rng.bits() as u8);
            continue;
        }
        let n = d.len();
        match rng.below(6) {
            0 => d[rng.below(n)] ^= 1 << rng.below(8),
            1 => d[rng.below(n)] = [0, 0xff, 0x7f, 0x80, rng.bits() as u8][rng.below(5)],
            2 => d.truncate(rng.below(n)),
            3 => {
                let at = rng.below(n + 1);
                let bytes: Vec<u8> = (0..1 + rng.below(8)).map(|_| rng.bits() as u8).collect();
                d.splice(at..at, bytes);
            }
            4 => {
                let from = rng.below(n);
                let to = (from + 1 + rng.below(4096)).min(n);
                let copy = d[from..to].to_vec();
                let at = rng.below(n + 1);
                d.splice(at..at, copy);
            }
            _ => length_edit(&mut d, rng),
        }
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_seed_and_an_execution_give_the_same_input_again() {
        let seed = b"[vehicle]\nspeed_kmh = 160.0\n".to_vec();
        let a = mutate(&seed, &mut Rng::new(7, 3));
        assert_eq!(a, mutate(&seed, &mut Rng::new(7, 3)));
        let differ = (0..20)
            .filter(|&e| mutate(&seed, &mut Rng::new(7, e)) != seed)
            .count();
        assert!(differ >= 15, "only {differ} of 20 mutated");
    }

    #[test]
    fn length_fields_of_a_real_log_are_found() {
        let data = std::fs::read(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../samples/paper-baseline.mcap"
        ))
        .expect("samples/paper-baseline.mcap");
        let f = mcap_length_fields(&data);
        assert!(f.len() > 10, "{} length fields", f.len());
        assert_eq!(f[0], 9);
    }
}
