//! A received message's step against the node's last computed step (protocol: "Past, duplicate and future
//! messages").

/// Where the step `k` of a received message stands against the last computed step `l`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepClass {
    /// `k < l`: older than the last computed step; dropped and counted ("past step").
    Past,
    /// `k == l`: a duplicate of the computed step (a resend); the node republishes its cached outputs of
    /// that step and computes nothing.
    Duplicate,
    /// `k > l`, or nothing computed yet: buffered in its ring slot until its step comes.
    Future,
    /// Further ahead than the ring holds (`k > l + depth`): refused and counted ("future step").
    TooFar,
}

impl StepClass {
    /// Classifies step `k` against the last computed step `last` (None: nothing computed yet, every step
    /// is [`StepClass::Future`]). Never [`StepClass::TooFar`]: the rings of the arm and the coordinator
    /// evict by step instead.
    pub fn of(k: i64, last: Option<i64>) -> StepClass {
        match last {
            Some(l) if k < l => StepClass::Past,
            Some(l) if k == l => StepClass::Duplicate,
            _ => StepClass::Future,
        }
    }

    /// As [`StepClass::of`], with a ring of `depth` steps after `last`: a step beyond `last + depth` is
    /// [`StepClass::TooFar`].
    pub fn within(k: i64, last: Option<i64>, depth: usize) -> StepClass {
        match (StepClass::of(k, last), last) {
            (StepClass::Future, Some(l)) if k as i128 > l as i128 + depth as i128 => {
                StepClass::TooFar
            }
            (c, _) => c,
        }
    }

    /// Past or duplicate: the step is computed already (nothing to buffer).
    pub fn is_old(self) -> bool {
        matches!(self, StepClass::Past | StepClass::Duplicate)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use StepClass::*;

    #[test]
    fn classification_table() {
        // (k, last computed, depth) -> class
        let table = [
            (4, Some(5), 4, Past),
            (5, Some(5), 4, Duplicate),
            (6, Some(5), 4, Future),
            (9, Some(5), 4, Future),
            (10, Some(5), 4, TooFar),
            (-1, Some(0), 4, Past),
            (0, None, 4, Future),
            (1_000_000, None, 4, Future),
            (-3, None, 4, Future),
        ];
        for (k, last, depth, class) in table {
            assert_eq!(
                StepClass::within(k, last, depth),
                class,
                "k {k} last {last:?}"
            );
            let unbounded = if class == TooFar { Future } else { class };
            assert_eq!(StepClass::of(k, last), unbounded, "k {k} last {last:?}");
        }
        assert!(Past.is_old() && Duplicate.is_old() && !Future.is_old() && !TooFar.is_old());
        assert_eq!(StepClass::within(i64::MAX, Some(i64::MAX - 1), 1), Future);
    }
}
