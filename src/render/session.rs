//! A render session: what stays built between renders of one scene, for the viewport.
//! The meshes' BVHs (BLAS, in each mesh's local space) are built once; a render builds
//! only the instance-level BVH over them (every instance two-level, none baked), so a
//! camera move or an instance's new transform costs a TLAS over the instance boxes, and
//! light, material, film and environment edits cost what the render scene's tables cost.
//! Caches of methods (the irradiance cache of `ic`) are kept while the scene is unchanged
//! apart from the camera.
//!
//! Meshes are only ever appended to a [`Scene`], so mesh `i`'s BVH stays valid; new meshes
//! get theirs at the next render. A scene whose meshes were replaced needs a new session.

use super::{RenderOptions, RenderOutput, render_with};
use crate::cache::kept::KeptCaches;
use crate::geometry::blas::Blas;
use crate::integrators::Event;
use crate::scene::Scene;
use crate::{Error, Result};
use rayon::prelude::*;
use serde_json::{Value, json};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// What [`render_with`] reuses; the default keeps nothing (a single render).
#[derive(Default)]
pub struct Kept {
    /// One BVH per mesh (None: bake and build as a single render does).
    pub blas: Option<Vec<Arc<Blas>>>,
    pub caches: KeptCaches,
    /// The render's cancel flag (a session's can be set from another thread).
    pub cancel: Arc<AtomicBool>,
}

/// Counters of a session (the report's `session`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SessionStats {
    pub renders: u64,
    /// Mesh BVHs built (each mesh once, unless a new session is made).
    pub blas_builds: u64,
    /// Times the kept method caches were dropped because the scene changed.
    pub cache_resets: u64,
}

#[derive(Default)]
pub struct Session {
    kept: Kept,
    /// Triangles of each mesh the BVHs were built for.
    meshes: Vec<usize>,
    pub stats: SessionStats,
}

impl Session {
    pub fn new() -> Session {
        Session {
            kept: Kept {
                blas: Some(Vec::new()),
                ..Default::default()
            },
            ..Default::default()
        }
    }

    /// A flag that cancels the running render when set from any thread (it stops at its
    /// next check, without waiting for an event); each [`Self::render`] clears it first.
    pub fn cancel_flag(&self) -> Arc<AtomicBool> {
        self.kept.cancel.clone()
    }

    /// The scene changed other than by its camera: kept method caches no longer hold.
    pub fn scene_changed(&mut self) {
        if !self.kept.caches.is_empty() {
            self.stats.cache_resets += 1;
        }
        self.kept.caches.clear();
    }

    /// Build the BVHs of meshes added since the last render; refuses a scene whose meshes
    /// are not those of the earlier renders (fewer, or a mesh of another size).
    fn sync_meshes(&mut self, scene: &Scene) -> Result<()> {
        let sizes: Vec<usize> = scene.meshes.iter().map(|m| m.indices.len()).collect();
        let n = self.meshes.len();
        if sizes.len() < n || sizes[..n] != self.meshes[..] {
            return Err(Error::Invalid(format!(
                "render session: the scene's meshes changed ({} meshes, the session built {n}); \
                 start a new session for a new scene",
                sizes.len()
            )));
        }
        let new: Vec<Arc<Blas>> = scene.meshes[n..]
            .par_iter()
            .map(|m| Arc::new(Blas::build(m)))
            .collect();
        self.stats.blas_builds += new.len() as u64;
        self.kept.blas.get_or_insert_with(Vec::new).extend(new);
        self.meshes = sizes;
        Ok(())
    }

    /// Render `scene` (the session's scene, edited in place between renders) as
    /// [`super::render`] does, reusing what the session keeps. The report gains `session`.
    pub fn render(
        &mut self,
        scene: &Scene,
        opts: &RenderOptions,
        sink: &mut dyn FnMut(Event) -> bool,
    ) -> Result<RenderOutput> {
        self.kept.cancel.store(false, Ordering::Relaxed);
        let t = std::time::Instant::now();
        let built_before = self.stats.blas_builds;
        self.sync_meshes(scene)?;
        let bvh_secs = t.elapsed().as_secs_f64();
        self.stats.renders += 1;
        let mut out = render_with(scene, opts, sink, &mut self.kept)?;
        if let Value::Object(m) = &mut out.report {
            m.insert(
                "session".into(),
                json!({
                    "renders": self.stats.renders,
                    "blas_built": self.stats.blas_builds - built_before,
                    "blas_builds": self.stats.blas_builds,
                    "blas_seconds": bvh_secs,
                    "cache_resets": self.stats.cache_resets,
                    "kept_caches": self.kept.caches.len(),
                }),
            );
        }
        Ok(out)
    }
}
