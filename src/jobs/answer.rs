//! A job's answer as stored, so that it is served without being parsed
//! again: an evaluation's answer whole, a ranking's cut around its rows
//! (the text before them, each row's text, the text after), so that a page
//! of it is read from the store row by row. The cut is made once, when the
//! job ends, off the async runtime; joined again, the pieces are the
//! synchronous answer's bytes.

use serde::de::{MapAccess, Visitor};
use serde::{Deserialize, Deserializer};
use serde_json::value::RawValue;

use super::store::Window;

/// A job's answer, as stored.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Answer {
    /// Served whole (an evaluation's answer).
    Whole(String),
    /// A ranking, its rows apart.
    Ranking(Ranking),
}

/// A ranking answer's JSON text cut around the rows of its `ranking`:
/// `head` ends with the list's `[`, `tail` starts with its `]`, and
/// `head`, the rows joined by commas, then `tail` are the answer's text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Ranking {
    pub head: String,
    pub rows: Vec<String>,
    pub tail: String,
}

/// What a read of an answer gives back.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Page {
    /// An answer served whole.
    Whole(String),
    /// The rows of a ranking in the window read, and how many it has in all.
    Rows { ranking: Ranking, total: u64 },
    /// A ranking stored whole (by a version before rankings were stored
    /// row by row): to be cut with [`Ranking::split`] off the runtime.
    Unsplit(String),
}

impl Answer {
    /// The answer of a ranking job from its JSON text, cut around its
    /// rows; whole when it has no `ranking` list to cut.
    pub fn ranking(text: String) -> Self {
        match Ranking::split(&text) {
            Ok(ranking) => Answer::Ranking(ranking),
            Err(_) => Answer::Whole(text),
        }
    }
}

impl Ranking {
    /// `text`, a ranking answer (a JSON object with a `ranking` list), cut
    /// around the list's rows; every byte kept as it is.
    pub fn split(text: &str) -> Result<Self, serde_json::Error> {
        let Fields(fields) = serde_json::from_str(text)?;
        let mut head = String::from("{");
        let mut rows = None;
        let mut tail = String::new();
        for (i, (key, value)) in fields.iter().enumerate() {
            let separator = if i > 0 { "," } else { "" };
            let field = format!("{separator}{}:", serde_json::to_string(key)?);
            if rows.is_none() && key == "ranking" {
                let listed: Vec<&RawValue> = serde_json::from_str(value.get())?;
                rows = Some(listed.iter().map(|r| r.get().to_owned()).collect());
                head.push_str(&field);
                head.push('[');
                tail.push(']');
            } else {
                let out = if rows.is_some() { &mut tail } else { &mut head };
                out.push_str(&field);
                out.push_str(value.get());
            }
        }
        tail.push('}');
        let rows = rows.ok_or_else(|| serde::de::Error::missing_field("ranking"))?;
        Ok(Self { head, rows, tail })
    }

    /// The rows in `window` only, and how many there are in all.
    pub fn window(mut self, window: Window) -> (Self, u64) {
        let total = self.rows.len() as u64;
        let start = usize::try_from(window.offset)
            .unwrap_or(usize::MAX)
            .min(self.rows.len());
        let end = start
            .saturating_add(usize::try_from(window.limit).unwrap_or(usize::MAX))
            .min(self.rows.len());
        self.rows.truncate(end);
        self.rows.drain(..start);
        (self, total)
    }

    /// The answer's text with these rows.
    pub fn join(&self) -> String {
        let size = self.head.len()
            + self.tail.len()
            + self.rows.iter().map(|r| r.len() + 1).sum::<usize>();
        let mut text = String::with_capacity(size);
        text.push_str(&self.head);
        for (i, row) in self.rows.iter().enumerate() {
            if i > 0 {
                text.push(',');
            }
            text.push_str(row);
        }
        text.push_str(&self.tail);
        text
    }
}

/// An object's fields in their order, each value's text kept as it is.
struct Fields(Vec<(String, Box<RawValue>)>);

impl<'de> Deserialize<'de> for Fields {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Ordered;
        impl<'de> Visitor<'de> for Ordered {
            type Value = Fields;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a JSON object")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Fields, A::Error> {
                let mut out = Vec::new();
                while let Some(entry) = map.next_entry::<String, Box<RawValue>>()? {
                    out.push(entry);
                }
                Ok(Fields(out))
            }
        }
        deserializer.deserialize_map(Ordered)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = r#"{"arms":["A","B"],"ranking":[{"rank":1,"mag":0.1},{"rank":2,"mag":0.30000000000000004},{"rank":3}],"settings":{"x":1e-7}}"#;

    fn page(offset: u64, limit: u64) -> (String, u64) {
        let ranking = Ranking::split(TEXT).expect("splits");
        let (shown, total) = ranking.window(Window { offset, limit });
        (shown.join(), total)
    }

    #[test]
    fn a_ranking_joined_again_is_every_byte_of_its_text() {
        let ranking = Ranking::split(TEXT).expect("splits");
        assert_eq!(ranking.head, r#"{"arms":["A","B"],"ranking":["#);
        assert_eq!(ranking.tail, r#"],"settings":{"x":1e-7}}"#);
        assert_eq!(ranking.rows[1], r#"{"rank":2,"mag":0.30000000000000004}"#);
        assert_eq!(ranking.join(), TEXT);
        assert_eq!(page(0, 10), (TEXT.to_owned(), 3));
    }

    #[test]
    fn a_page_of_a_ranking_keeps_every_other_byte() {
        assert_eq!(
            page(1, 1).0,
            r#"{"arms":["A","B"],"ranking":[{"rank":2,"mag":0.30000000000000004}],"settings":{"x":1e-7}}"#
        );
        assert!(page(7, 2).0.contains(r#""ranking":[]"#));
        assert_eq!(page(2, u64::MAX).1, 3);
    }

    #[test]
    fn an_answer_without_a_ranking_stays_whole() {
        let text = r#"{"arm":"A","evaluated":2}"#.to_owned();
        assert_eq!(Answer::ranking(text.clone()), Answer::Whole(text));
        let first = r#"{"ranking":[],"x":1}"#.to_owned();
        let Answer::Ranking(empty) = Answer::ranking(first.clone()) else {
            panic!("an empty ranking is still a ranking")
        };
        assert_eq!((empty.rows.len(), empty.join()), (0, first));
    }
}
