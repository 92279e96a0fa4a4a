//! A chunk's result as stored: the engine's [`Partial`] as JSON, every `f64`
//! as its IEEE-754 bits (a `u64`), so that a result read back is the very
//! value written and a job's ranking equals the synchronous one bit for bit.
//! The engine knows no serde; this is the only place a `Partial` is encoded.

use serde::{Deserialize, Serialize};

use graspmap_engine::cooperate::{Partial, Row};
use graspmap_engine::mag::Scores;

/// The stored form of a [`Partial`].
#[derive(Debug, Serialize, Deserialize)]
struct Stored {
    evaluated: u64,
    feasible: u64,
    keep: u64,
    /// `f64::to_bits` of the floor.
    floor: u64,
    /// `[mag, c, d, r]` as bits, then the assignment and the branch combination.
    rows: Vec<StoredRow>,
    /// The rows kept for the Pareto front, when the job asked for it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pareto: Option<Vec<StoredRow>>,
}

type StoredRow = (u64, u64, u64, u64, u64, u32);

fn store_row(r: &Row) -> StoredRow {
    (
        r.scores.mag.to_bits(),
        r.scores.c.to_bits(),
        r.scores.d.to_bits(),
        r.scores.r.to_bits(),
        r.assignment,
        r.combo,
    )
}

fn load_row((mag, c, d, r, assignment, combo): StoredRow) -> Row {
    Row {
        scores: Scores {
            mag: f64::from_bits(mag),
            c: f64::from_bits(c),
            d: f64::from_bits(d),
            r: f64::from_bits(r),
        },
        assignment,
        combo,
    }
}

/// The JSON text of `partial`, compacted to the rows that can still rank.
pub fn encode(partial: Partial) -> Result<String, serde_json::Error> {
    let partial = partial.compact();
    let stored = Stored {
        evaluated: partial.evaluated,
        feasible: partial.feasible,
        keep: partial.keep() as u64,
        floor: partial.floor().to_bits(),
        rows: partial.rows().iter().map(store_row).collect(),
        pareto: partial
            .pareto_rows()
            .map(|p| p.iter().map(store_row).collect()),
    };
    serde_json::to_string(&stored)
}

/// The [`Partial`] that [`encode`] wrote.
pub fn decode(text: &str) -> Result<Partial, serde_json::Error> {
    let stored: Stored = serde_json::from_str(text)?;
    let rows = stored.rows.into_iter().map(load_row).collect();
    let pareto = stored.pareto.map(|p| p.into_iter().map(load_row).collect());
    Ok(Partial::from_parts(
        stored.evaluated,
        stored.feasible,
        usize::try_from(stored.keep).unwrap_or(usize::MAX),
        f64::from_bits(stored.floor),
        rows,
    )
    .with_pareto_rows(pareto))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(mag: f64, assignment: u64) -> Row {
        Row {
            scores: Scores {
                mag,
                c: mag / 3.0,
                d: 0.1 + mag / 7.0,
                r: std::f64::consts::PI / mag.max(1e-300),
            },
            assignment,
            combo: (assignment % 4) as u32,
        }
    }

    #[test]
    fn a_partial_reads_back_bit_for_bit_and_ranks_the_same() {
        let mut p = Partial::new(5);
        for i in 0..3000u64 {
            p.push(row(
                ((i * 7919) % 613) as f64 * 1e-3 + (i % 3) as f64 * 0.4e-12,
                i,
            ));
        }
        p.evaluated = 12_000;
        let expected = p.clone().into_ranking();
        let back = decode(&encode(p.clone()).expect("encodes")).expect("decodes");
        assert_eq!((back.evaluated, back.feasible), (12_000, 3000));
        assert!(back.rows().len() < p.rows().len(), "compacted");
        assert_eq!(back.clone().into_ranking(), expected);
        // Chunks compacted and stored, then merged, rank as the whole does.
        let rows: Vec<Row> = (0..3000u64)
            .map(|i| {
                row(
                    ((i * 7919) % 613) as f64 * 1e-3 + (i % 3) as f64 * 0.4e-12,
                    i,
                )
            })
            .collect();
        let merged = rows
            .chunks(77)
            .map(|c| {
                let mut part = Partial::new(5);
                c.iter().for_each(|r| part.push(*r));
                decode(&encode(part).expect("encodes")).expect("decodes")
            })
            .fold(Partial::new(5), Partial::merge);
        assert_eq!(merged.into_ranking(), expected);
    }

    #[test]
    fn an_empty_partial_keeps_its_infinite_floor() {
        let back = decode(&encode(Partial::new(0)).expect("encodes")).expect("decodes");
        assert_eq!(back, Partial::new(0));
    }
}
