//! Stable counting sorts of indices by small integer keys: how the sparse patterns are put in
//! column (and row) order, and how items are grouped by the joint or body they belong to, in
//! time linear in the items and the keys.

/// `items` in order of `key(item)` (each below `n`), ties in their own order, and where each
/// key's run starts: key k's items are `sorted[start[k]..start[k + 1]]`.
pub(crate) fn counting_sort(
    n: usize,
    items: impl Iterator<Item = usize> + Clone,
    key: impl Fn(usize) -> usize + Clone,
) -> (Vec<usize>, Vec<usize>) {
    place(n, items.map(|i| (key(i), i)))
}

/// The one counting sort: the `(key, item)` pairs (keys below `n`) placed in order of key, ties
/// in their own order, and where each key's run starts.
fn place<T: Copy>(
    n: usize,
    pairs: impl Iterator<Item = (usize, T)> + Clone,
) -> (Vec<usize>, Vec<T>) {
    // two passes over the pairs (count, then place), so that nothing but the result is
    // allocated: `start` first counts each key (at k + 1), then is summed up; while placing,
    // start[k] is key k's next free place, and it ends as the start of key k + 1, so one shift
    // puts it back
    let mut start = vec![0usize; n + 1];
    let mut len = 0;
    let mut fill = None;
    for (k, item) in pairs.clone() {
        start[k + 1] += 1;
        len += 1;
        fill.get_or_insert(item);
    }
    let Some(fill) = fill else {
        return (start, Vec::new());
    };
    for k in 0..n {
        start[k + 1] += start[k];
    }
    let mut items = vec![fill; len];
    for (k, item) in pairs {
        items[start[k]] = item;
        start[k] += 1;
    }
    start.copy_within(0..n, 1);
    start[0] = 0;
    (start, items)
}

pub(crate) fn counting_order(n: usize, keys: &[usize]) -> (Vec<usize>, Vec<usize>) {
    counting_sort(n, 0..keys.len(), |i| keys[i])
}

/// The items in order of (`major[i]`, `minor[i]`) (below `n_major`, `n_minor`), ties in their
/// own order, and where each major key's run starts (as [`counting_sort`]): two counting
/// sorts, by the minor key and then, stably, by the major one.
pub(crate) fn counting_order_pairs(
    (n_major, major): (usize, &[usize]),
    (n_minor, minor): (usize, &[usize]),
) -> (Vec<usize>, Vec<usize>) {
    let (_, by_minor) = counting_order(n_minor, minor);
    counting_sort(n_major, by_minor.into_iter(), |i| major[i])
}

/// Items grouped by an index below `n`, in the order they came: the index's items are one
/// slice (one allocation for all, where a list per index would be one each).
#[derive(Debug, Clone)]
pub(crate) struct Grouped<T> {
    start: Vec<usize>,
    items: Vec<T>,
}

impl<T: Copy> Grouped<T> {
    /// Groups the `(index, item)` pairs by index (each below `n`).
    pub(crate) fn new(n: usize, pairs: impl Iterator<Item = (usize, T)> + Clone) -> Self {
        let (start, items) = place(n, pairs);
        Grouped { start, items }
    }

    /// The number of indices (groups, empty ones included).
    pub(crate) fn len(&self) -> usize {
        self.start.len() - 1
    }

    /// The number of items, over all indices.
    pub(crate) fn items(&self) -> usize {
        self.items.len()
    }

    /// Where index `i`'s items start among all of them (`i` up to the number of indices).
    pub(crate) fn start(&self, i: usize) -> usize {
        self.start[i]
    }

    /// All the items, index by index.
    pub(crate) fn all(&self) -> &[T] {
        &self.items
    }

    /// The items of index `i`, in the order they came.
    pub(crate) fn of(&self, i: usize) -> &[T] {
        &self.items[self.start[i]..self.start[i + 1]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orders_stably_by_key_and_by_pairs() {
        let (start, order) = counting_order(3, &[2, 0, 2, 1, 0]);
        assert_eq!(order, vec![1, 4, 3, 0, 2]);
        assert_eq!(start, vec![0, 2, 3, 5]);
        // (major, minor): (1, 2), (0, 1), (1, 0), (0, 1), (1, 2)
        let (start, order) = counting_order_pairs((2, &[1, 0, 1, 0, 1]), (3, &[2, 1, 0, 1, 2]));
        assert_eq!(order, vec![1, 3, 2, 0, 4]);
        assert_eq!(start, vec![0, 2, 5]);
        let g = Grouped::new(3, [(2, 'a'), (0, 'b'), (2, 'c')].into_iter());
        assert_eq!(
            (g.of(0), g.of(1), g.of(2)),
            (&['b'][..], &[][..], &['a', 'c'][..])
        );
    }
}
