//! Caches a render session keeps between renders of an unchanged scene (the viewport: the
//! camera moves, nothing else): each method's records by a key naming the method and its
//! settings, in [`super::file`]'s format (world space, so a camera move only shifts them).

use std::collections::HashMap;
use std::sync::Mutex;

#[derive(Default)]
pub struct KeptCaches {
    by_key: Mutex<HashMap<String, Vec<u8>>>,
}

impl KeptCaches {
    /// The bytes kept under `key`, if any.
    pub fn get(&self, key: &str) -> Option<Vec<u8>> {
        self.by_key.lock().ok()?.get(key).cloned()
    }

    pub fn put(&self, key: &str, bytes: Vec<u8>) {
        if let Ok(mut m) = self.by_key.lock() {
            m.insert(key.to_string(), bytes);
        }
    }

    /// Forget everything (the scene changed).
    pub fn clear(&self) {
        if let Ok(mut m) = self.by_key.lock() {
            m.clear();
        }
    }

    pub fn len(&self) -> usize {
        self.by_key.lock().map_or(0, |m| m.len())
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
