//! Dense typed ids and the vector they index, after Aries' `ref_store.rs`.
//!
//! An id is a `u32` newtype made by the crate's `typed_id!` macro; an [`IdVec<K, V>`] is a `Vec<V>` that is
//! indexed by `K` only, so a node id cannot index the instances and no `as usize` cast is
//! written where a table is read.

use std::fmt;
use std::marker::PhantomData;
use std::ops::{Index, IndexMut};

/// A dense id: a position in an [`IdVec`].
pub trait Id: Copy + Eq + Ord + fmt::Debug {
    /// The id at position `i`.
    fn from_index(i: usize) -> Self;
    /// Its position.
    fn index(self) -> usize;
}

/// Declares a dense id: a `u32` newtype implementing [`Id`].
macro_rules! typed_id {
    ($(#[$doc:meta])* $vis:vis struct $name:ident;) => {
        $(#[$doc])*
        #[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
        $vis struct $name(u32);

        impl $name {
            /// The id at position `i` (as [`crate::id::Id::from_index`], usable in `const`).
            #[inline]
            pub const fn new(i: u32) -> Self {
                $name(i)
            }
            /// Its position, as stored.
            #[inline]
            pub const fn raw(self) -> u32 {
                self.0
            }
        }

        impl $crate::id::Id for $name {
            #[inline]
            fn from_index(i: usize) -> Self {
                debug_assert!(i < u32::MAX as usize);
                $name(i as u32)
            }
            #[inline]
            fn index(self) -> usize {
                self.0 as usize
            }
        }

        impl std::fmt::Debug for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "{}({})", stringify!($name), self.0)
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "{}", self.0)
            }
        }
    };
}
pub(crate) use typed_id;

/// A vector indexed by the id `K`.
pub struct IdVec<K, V> {
    items: Vec<V>,
    key: PhantomData<fn(K) -> K>,
}

impl<K: Id, V> IdVec<K, V> {
    /// An empty vector.
    pub const fn new() -> Self {
        IdVec {
            items: Vec::new(),
            key: PhantomData,
        }
    }

    /// `n` copies of `v`.
    pub fn from_elem(v: V, n: usize) -> Self
    where
        V: Clone,
    {
        IdVec::from(vec![v; n])
    }

    /// How many items.
    #[inline]
    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// Whether there is none.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// The id the next push gets.
    #[inline]
    pub fn next_key(&self) -> K {
        K::from_index(self.items.len())
    }

    /// Appends `v`, returning its id.
    #[inline]
    pub fn push(&mut self, v: V) -> K {
        let k = self.next_key();
        self.items.push(v);
        k
    }

    /// Removes the last item.
    #[inline]
    pub fn pop(&mut self) -> Option<V> {
        self.items.pop()
    }

    /// The last item.
    #[inline]
    pub fn last(&self) -> Option<&V> {
        self.items.last()
    }

    /// The item of `k`, if there is one.
    #[inline]
    pub fn get(&self, k: K) -> Option<&V> {
        self.items.get(k.index())
    }

    /// The item of `k` to change, if there is one.
    #[inline]
    pub fn get_mut(&mut self, k: K) -> Option<&mut V> {
        self.items.get_mut(k.index())
    }

    /// Every id, in order.
    pub fn keys(&self) -> std::iter::Map<std::ops::Range<usize>, fn(usize) -> K> {
        (0..self.items.len()).map(K::from_index as fn(usize) -> K)
    }

    /// Every item, in order.
    #[inline]
    pub fn iter(&self) -> std::slice::Iter<'_, V> {
        self.items.iter()
    }

    /// Every item to change, in order.
    #[inline]
    pub fn iter_mut(&mut self) -> std::slice::IterMut<'_, V> {
        self.items.iter_mut()
    }

    /// Every item with its id, in order.
    pub fn enumerate(&self) -> impl DoubleEndedIterator<Item = (K, &V)> + ExactSizeIterator {
        self.items
            .iter()
            .enumerate()
            .map(|(i, v)| (K::from_index(i), v))
    }

    /// The items as a slice (indexed by position).
    #[inline]
    pub fn as_slice(&self) -> &[V] {
        &self.items
    }

    /// Keeps the first `n` items.
    #[inline]
    pub fn truncate(&mut self, n: usize) {
        self.items.truncate(n);
    }

    /// Removes every item.
    #[inline]
    pub fn clear(&mut self) {
        self.items.clear();
    }

    /// Resizes to `n` items, filling with `v`.
    pub fn resize(&mut self, n: usize, v: V)
    where
        V: Clone,
    {
        self.items.resize(n, v);
    }

    /// Appends the items of `it`.
    pub fn extend(&mut self, it: impl IntoIterator<Item = V>) {
        self.items.extend(it);
    }

    /// The id of the first item that satisfies `f`.
    pub fn position(&self, f: impl FnMut(&V) -> bool) -> Option<K> {
        self.items.iter().position(f).map(K::from_index)
    }

    /// The allocated bytes of the items themselves.
    pub fn capacity_bytes(&self) -> usize {
        self.items.capacity() * std::mem::size_of::<V>()
    }
}

impl<K, V> Default for IdVec<K, V> {
    fn default() -> Self {
        IdVec {
            items: Vec::new(),
            key: PhantomData,
        }
    }
}

impl<K, V: Clone> Clone for IdVec<K, V> {
    fn clone(&self) -> Self {
        IdVec {
            items: self.items.clone(),
            key: PhantomData,
        }
    }

    fn clone_from(&mut self, other: &Self) {
        self.items.clone_from(&other.items);
    }
}

impl<K, V: fmt::Debug> fmt::Debug for IdVec<K, V> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.items.fmt(f)
    }
}

impl<K, V: PartialEq> PartialEq for IdVec<K, V> {
    fn eq(&self, other: &Self) -> bool {
        self.items == other.items
    }
}

impl<K, V: Eq> Eq for IdVec<K, V> {}

impl<K, V> From<Vec<V>> for IdVec<K, V> {
    fn from(items: Vec<V>) -> Self {
        IdVec {
            items,
            key: PhantomData,
        }
    }
}

impl<K, V> FromIterator<V> for IdVec<K, V> {
    fn from_iter<I: IntoIterator<Item = V>>(it: I) -> Self {
        IdVec::from(it.into_iter().collect::<Vec<V>>())
    }
}

impl<K: Id, V> Index<K> for IdVec<K, V> {
    type Output = V;
    #[inline]
    fn index(&self, k: K) -> &V {
        &self.items[k.index()]
    }
}

impl<K: Id, V> IndexMut<K> for IdVec<K, V> {
    #[inline]
    fn index_mut(&mut self, k: K) -> &mut V {
        &mut self.items[k.index()]
    }
}

impl<'a, K, V> IntoIterator for &'a IdVec<K, V> {
    type Item = &'a V;
    type IntoIter = std::slice::Iter<'a, V>;
    fn into_iter(self) -> Self::IntoIter {
        self.items.iter()
    }
}

impl<'a, K, V> IntoIterator for &'a mut IdVec<K, V> {
    type Item = &'a mut V;
    type IntoIter = std::slice::IterMut<'a, V>;
    fn into_iter(self) -> Self::IntoIter {
        self.items.iter_mut()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    typed_id!(
        /// A test id.
        struct Thing;
    );

    #[test]
    fn pushes_give_the_ids_that_index_them() {
        let mut v: IdVec<Thing, &str> = IdVec::new();
        let a = v.push("a");
        let b = v.push("b");
        assert_eq!((a.index(), b.raw()), (0, 1));
        assert_eq!((v[a], v[b]), ("a", "b"));
        v[a] = "c";
        assert_eq!(
            v.enumerate().collect::<Vec<_>>(),
            vec![(a, &"c"), (b, &"b")]
        );
        assert_eq!(v.keys().collect::<Vec<_>>(), vec![a, b]);
        assert_eq!(v.position(|&s| s == "b"), Some(b));
        assert_eq!(v.get(Thing::new(2)), None);
    }
}
