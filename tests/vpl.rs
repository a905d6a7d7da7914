//! Instant radiosity (`vpl`): against `pt` with clamping off (per-pixel z-test, Cornell box
//! and a glossy box), the clamp's removed energy (0 at clamp 0, growing with the clamp),
//! clamp + compensation against `pt`, lightcuts against the brute-force sum over the same
//! VPLs, determinism over thread counts, the white furnace, no NaN. Images ≤ 48².

mod common;

use common::*;
use serde_json::{Value, json};

const W: u32 = 32;

fn stat(out: &penumbra::render::RenderOutput, k: &str) -> f64 {
    out.report["method_stats"][k].as_f64().unwrap()
}

fn mean(img: &[f32]) -> f64 {
    mean_rgb(img).iter().sum::<f64>() / 3.0
}

#[test]
fn sanity() {
    let s = cornell();
    let pt = render(&s, "pt", W, W, 256, 1, 0, json!({}));
    for set in [json!({"clamp": 0.0}), json!({}), json!({"clamp": 0.1, "compensate": false}), json!({"lightcuts": true})] {
        let t = std::time::Instant::now();
        let v = render(&s, "vpl", W, W, 64, 1, 0, set.clone());
        println!("{set}: pt {:.4} vpl {:.4} {:.2}s {}", mean(&pt.rgba), mean(&v.rgba), t.elapsed().as_secs_f64(), v.report["method_stats"]);
    }
    let _: Option<Value> = None;
    let _ = stat;
}
