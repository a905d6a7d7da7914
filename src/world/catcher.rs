//! Shadow catchers in the render scene: which instances are catchers, and the scene's second
//! view in which only they exist (every other instance passed through by every ray), where
//! a catcher receives the light it would receive without the other objects.

use super::RenderScene;
use crate::scene::Scene;

impl<'a> RenderScene<'a> {
    /// Is instance `i` a shadow catcher (and no holdout, which wins, as in Cycles)?
    #[inline]
    pub fn is_catcher(&self, i: u32) -> bool {
        self.visibility
            .get(i as usize)
            .is_some_and(|v| v.shadow_catcher && !v.holdout)
    }

    pub fn has_catchers(&self) -> bool {
        (0..self.visibility.len()).any(|i| self.is_catcher(i as u32))
    }

    /// This render scene's view with only its shadow catchers visible (instance ids
    /// unchanged; a render session's mesh BVHs reused).
    pub fn catchers_only(&self) -> RenderScene<'a> {
        let scene: &'a Scene = self.scene;
        let (w, h) = (self.camera.width, self.camera.height);
        let mut rs = RenderScene::build_with(scene, w, h, self.kept_blas.as_deref());
        rs.catcher_only = true;
        rs.masked = true;
        rs
    }
}
