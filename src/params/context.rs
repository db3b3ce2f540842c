//! State shared while one scene is built: objects declared once and referred to many times
//! (a BSDF by `<ref>`, a texture, an image file several textures read) are built once.
//!
//! The context knows nothing of what it holds: each kind of object is a cache keyed by its
//! own key type, so that the plugin layers above can use it without this layer naming them.

use std::any::{Any, TypeId};
use std::collections::HashMap;
use std::hash::Hash;
use std::sync::Arc;

use super::node::Node;

/// Objects built so far while loading one scene, by kind and key.
#[derive(Default)]
pub struct LoadContext {
    /// One `HashMap<K, V>` for each (key, value) type pair, under that map's type id.
    caches: HashMap<TypeId, Box<dyn Any>>,
}

impl LoadContext {
    /// The object of type `V` stored under `key`, if one was.
    pub fn get<K, V>(&self, key: &K) -> Option<V>
    where
        K: Hash + Eq + 'static,
        V: Clone + 'static,
    {
        self.caches.get(&TypeId::of::<HashMap<K, V>>())?.downcast_ref::<HashMap<K, V>>()?.get(key).cloned()
    }

    /// Stores `value` under `key`, replacing any object of its type stored there.
    pub fn insert<K, V>(&mut self, key: K, value: V)
    where
        K: Hash + Eq + 'static,
        V: 'static,
    {
        let cache =
            self.caches.entry(TypeId::of::<HashMap<K, V>>()).or_insert_with(|| Box::new(HashMap::<K, V>::new()));
        // The map under this id was made with exactly these types just above or by an earlier call.
        cache.downcast_mut::<HashMap<K, V>>().expect("a cache holds the types of its id").insert(key, value);
    }

    /// How many objects of type `V` under keys of type `K` are stored.
    pub fn count<K, V>(&self) -> usize
    where
        K: Hash + Eq + 'static,
        V: 'static,
    {
        self.caches
            .get(&TypeId::of::<HashMap<K, V>>())
            .and_then(|c| c.downcast_ref::<HashMap<K, V>>())
            .map_or(0, |c| c.len())
    }
}

/// The key of a declaration by its identity: a declaration referenced twice (`<ref>`) is the
/// same node, and nodes stay alive while a scene is built.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct NodeKey(usize);

impl NodeKey {
    /// The key of `node`.
    pub fn of(node: &Arc<Node>) -> Self {
        Self(Arc::as_ptr(node) as usize)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn objects_are_kept_apart_by_key_and_type() {
        let mut ctx = LoadContext::default();
        ctx.insert(1usize, Arc::new(5u32));
        ctx.insert(1usize, "one");
        ctx.insert(2usize, Arc::new(7u32));
        assert_eq!(ctx.get::<usize, Arc<u32>>(&1).as_deref(), Some(&5));
        assert_eq!(ctx.get::<usize, &str>(&1), Some("one"));
        assert_eq!(ctx.get::<usize, Arc<u32>>(&3), None);
        assert_eq!(ctx.get::<u8, Arc<u32>>(&1), None);
        assert_eq!(ctx.count::<usize, Arc<u32>>(), 2);
        assert_eq!(ctx.count::<usize, &str>(), 1);
        ctx.insert(1usize, Arc::new(6u32));
        assert_eq!(ctx.get::<usize, Arc<u32>>(&1).as_deref(), Some(&6));
        assert_eq!(ctx.count::<usize, Arc<u32>>(), 2);
    }
}
