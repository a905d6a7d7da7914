//! White Noise Texture: the lookup3 hash of the coordinates' bits (Cycles `white_noise.h`).

use super::hash::{
    float_to_float, float2_to_float, float3_to_float, float3_to_float3, float4_to_float,
};
use glam::Vec3;

/// (value, colour) in `dims` dimensions.
pub fn white_noise(dims: u8, p: Vec3, w: f32) -> (f32, Vec3) {
    match dims {
        1 => (
            float_to_float(w),
            Vec3::new(
                float_to_float(w),
                float2_to_float(w, 1.0),
                float2_to_float(w, 2.0),
            ),
        ),
        2 => (
            float2_to_float(p.x, p.y),
            Vec3::new(
                float2_to_float(p.x, p.y),
                float3_to_float(Vec3::new(p.x, p.y, 1.0)),
                float3_to_float(Vec3::new(p.x, p.y, 2.0)),
            ),
        ),
        4 => (
            float4_to_float(p.x, p.y, p.z, w),
            Vec3::new(
                float4_to_float(p.x, p.y, p.z, w),
                float4_to_float(p.z, p.x, w, p.y),
                float4_to_float(w, p.z, p.y, p.x),
            ),
        ),
        _ => (float3_to_float(p), float3_to_float3(p)),
    }
}
