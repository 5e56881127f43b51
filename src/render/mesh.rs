//! A triangle mesh in pixel space with anti-aliased edges: every shape gets a one-pixel feather
//! whose colour fades to transparent, as egui does for its own shapes.

use egui::Color32;
use glam::DVec2;

/// One vertex: position [px] and premultiplied sRGB colour.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    /// Position in physical pixels, y down.
    pub position: [f32; 2],
    /// Premultiplied sRGB-encoded colour.
    pub color: [u8; 4],
}

/// Width of the anti-aliasing feather [px].
const FEATHER: f64 = 1.0;

/// Triangles to draw, in order.
#[derive(Debug, Clone, Default)]
pub struct Mesh {
    /// Vertices.
    pub vertices: Vec<Vertex>,
    /// Triangle list indices into `vertices`.
    pub indices: Vec<u32>,
}

fn outward_sign(points: &[DVec2]) -> f64 {
    let n = points.len();
    let area: f64 = (0..n)
        .map(|i| points[i].perp_dot(points[(i + 1) % n]))
        .sum();
    if area >= 0.0 { 1.0 } else { -1.0 }
}

/// Edge normal (unit) pointing to the right of the direction a → b in a y-down frame.
fn right_normal(a: DVec2, b: DVec2) -> DVec2 {
    let d = (b - a).normalize_or_zero();
    DVec2::new(d.y, -d.x)
}

impl Mesh {
    /// An empty mesh.
    pub fn new() -> Self {
        Self::default()
    }

    /// Removes everything, keeping the allocations.
    pub fn clear(&mut self) {
        self.vertices.clear();
        self.indices.clear();
    }

    fn vertex(&mut self, p: DVec2, color: Color32) -> u32 {
        let index = self.vertices.len() as u32;
        self.vertices.push(Vertex {
            position: [p.x as f32, p.y as f32],
            color: color.to_array(),
        });
        index
    }

    fn triangle(&mut self, a: u32, b: u32, c: u32) {
        self.indices.extend_from_slice(&[a, b, c]);
    }

    /// Fills a convex polygon, with a feathered edge.
    pub fn convex(&mut self, points: &[DVec2], fill: Color32) {
        let n = points.len();
        if n < 3 || points.iter().any(|p| !p.is_finite()) {
            return;
        }
        let sign = outward_sign(points);
        let base = self.vertices.len() as u32;
        for i in 0..n {
            let (prev, here, next) = (points[(i + n - 1) % n], points[i], points[(i + 1) % n]);
            let normal = miter(
                sign * right_normal(prev, here),
                sign * right_normal(here, next),
            );
            self.vertex(here - normal * (FEATHER / 2.0), fill);
            self.vertex(here + normal * (FEATHER / 2.0), Color32::TRANSPARENT);
        }
        let (inner, outer) = (
            |i: usize| base + 2 * i as u32,
            |i: usize| base + 2 * i as u32 + 1,
        );
        for i in 1..n - 1 {
            self.triangle(inner(0), inner(i), inner(i + 1));
        }
        for i in 0..n {
            let j = (i + 1) % n;
            self.triangle(inner(i), outer(i), outer(j));
            self.triangle(inner(i), outer(j), inner(j));
        }
    }

    /// Fills any simple polygon (ear clipping); its edge is anti-aliased by an outline stroke.
    pub fn polygon(&mut self, points: &[DVec2], fill: Color32) {
        let triangles = ear_clip(points);
        let base = self.vertices.len() as u32;
        for &p in points {
            self.vertex(p, fill);
        }
        for [a, b, c] in triangles {
            self.triangle(base + a as u32, base + b as u32, base + c as u32);
        }
        self.polyline(points, FEATHER, fill, true);
    }

    /// Strokes a polyline of `width` pixels with mitred joins.
    pub fn polyline(&mut self, points: &[DVec2], width: f64, color: Color32, closed: bool) {
        let n = points.len();
        if n < 2 || points.iter().any(|p| !p.is_finite()) {
            return;
        }
        // Lines thinner than the feather fade instead of shrinking.
        let (core, color) = if width < FEATHER {
            (0.0, color.gamma_multiply((width / FEATHER) as f32))
        } else {
            ((width - FEATHER) / 2.0, color)
        };
        let outer = core + FEATHER;
        let base = self.vertices.len() as u32;
        for i in 0..n {
            let prev = if i > 0 {
                Some(points[i - 1])
            } else if closed {
                Some(points[n - 1])
            } else {
                None
            };
            let next = if i + 1 < n {
                Some(points[i + 1])
            } else if closed {
                Some(points[0])
            } else {
                None
            };
            let here = points[i];
            let normal = match (prev, next) {
                (Some(a), Some(b)) => miter(right_normal(a, here), right_normal(here, b)),
                (Some(a), None) => right_normal(a, here),
                (None, Some(b)) => right_normal(here, b),
                (None, None) => DVec2::ZERO,
            };
            self.vertex(here + normal * outer, Color32::TRANSPARENT);
            self.vertex(here + normal * core, color);
            self.vertex(here - normal * core, color);
            self.vertex(here - normal * outer, Color32::TRANSPARENT);
        }
        let segments = if closed { n } else { n - 1 };
        for i in 0..segments {
            let (a, b) = (base + 4 * i as u32, base + 4 * ((i + 1) % n) as u32);
            for k in 0..3 {
                self.triangle(a + k, a + k + 1, b + k + 1);
                self.triangle(a + k, b + k + 1, b + k);
            }
        }
    }

    /// A filled disc.
    pub fn disc(&mut self, center: DVec2, radius: f64, fill: Color32) {
        self.convex(&circle_points(center, radius), fill);
    }

    /// A circle outline.
    pub fn ring(&mut self, center: DVec2, radius: f64, width: f64, color: Color32) {
        self.polyline(&circle_points(center, radius), width, color, true);
    }

    /// An arrow from `from` to `to` with a head `head` pixels long.
    pub fn arrow(&mut self, from: DVec2, to: DVec2, width: f64, head: f64, color: Color32) {
        let d = to - from;
        let length = d.length();
        if length < 1.0 || !length.is_finite() {
            return;
        }
        let dir = d / length;
        let head = head.min(length * 0.6);
        let neck = to - dir * head;
        self.polyline(&[from, neck], width, color, false);
        let side = dir.perp() * head * 0.5;
        self.convex(&[to, neck + side, neck - side], color);
    }
}

/// The joint normal of two unit edge normals, lengthened so the stroke keeps its width, with
/// the miter capped at twice the width for sharp corners.
fn miter(a: DVec2, b: DVec2) -> DVec2 {
    let sum = a + b;
    if sum.length_squared() < 1e-12 {
        return a;
    }
    let normal = sum.normalize();
    let cos = normal.dot(a).max(0.5);
    normal / cos
}

/// Points around a circle, enough for a smooth outline at its size.
fn circle_points(center: DVec2, radius: f64) -> Vec<DVec2> {
    let n = ((radius.abs() * 0.8).ceil() as usize).clamp(12, 96);
    (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            center + radius * DVec2::new(a.cos(), a.sin())
        })
        .collect()
}

/// Triangulates a simple polygon by ear clipping; returns index triples.
fn ear_clip(points: &[DVec2]) -> Vec<[usize; 3]> {
    let n = points.len();
    if n < 3 {
        return Vec::new();
    }
    let sign = outward_sign(points);
    let mut remaining: Vec<usize> = (0..n).collect();
    let mut out = Vec::with_capacity(n - 2);
    let convex = |a: DVec2, b: DVec2, c: DVec2| sign * (b - a).perp_dot(c - b) > 0.0;
    let inside = |p: DVec2, a: DVec2, b: DVec2, c: DVec2| {
        let s = |u: DVec2, v: DVec2| sign * (v - u).perp_dot(p - u) >= 0.0;
        s(a, b) && s(b, c) && s(c, a)
    };
    let mut guard = 0;
    while remaining.len() > 3 && guard < n * n {
        guard += 1;
        let m = remaining.len();
        let ear = (0..m).find(|&i| {
            let (ia, ib, ic) = (
                remaining[(i + m - 1) % m],
                remaining[i],
                remaining[(i + 1) % m],
            );
            let (a, b, c) = (points[ia], points[ib], points[ic]);
            convex(a, b, c)
                && remaining
                    .iter()
                    .filter(|&&k| k != ia && k != ib && k != ic)
                    .all(|&k| !inside(points[k], a, b, c))
        });
        let Some(i) = ear else { break };
        out.push([
            remaining[(i + m - 1) % m],
            remaining[i],
            remaining[(i + 1) % m],
        ]);
        remaining.remove(i);
    }
    if remaining.len() == 3 {
        out.push([remaining[0], remaining[1], remaining[2]]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(mesh: &Mesh, opaque_only: bool) -> f64 {
        mesh.indices
            .chunks(3)
            .filter(|t| {
                !opaque_only || t.iter().all(|&i| mesh.vertices[i as usize].color[3] == 255)
            })
            .map(|t| {
                let p = |i: u32| {
                    let v = mesh.vertices[i as usize].position;
                    DVec2::new(v[0] as f64, v[1] as f64)
                };
                ((p(t[1]) - p(t[0])).perp_dot(p(t[2]) - p(t[0]))).abs() / 2.0
            })
            .sum()
    }

    #[test]
    fn a_convex_fill_covers_its_area_with_a_one_pixel_feather() {
        let mut mesh = Mesh::new();
        let square = [
            DVec2::new(0.0, 0.0),
            DVec2::new(10.0, 0.0),
            DVec2::new(10.0, 10.0),
            DVec2::new(0.0, 10.0),
        ];
        mesh.convex(&square, Color32::RED);
        // Opaque core is the square shrunk by half a pixel: 9 × 9.
        assert!((area(&mesh, true) - 81.0).abs() < 1e-3);
        // Core plus feather reach half a pixel beyond: 11 × 11.
        assert!((area(&mesh, false) - 121.0).abs() < 1e-3);
    }

    #[test]
    fn ear_clipping_triangulates_a_concave_polygon() {
        // An L shape of area 3.
        let l = [
            DVec2::new(0.0, 0.0),
            DVec2::new(2.0, 0.0),
            DVec2::new(2.0, 1.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(1.0, 2.0),
            DVec2::new(0.0, 2.0),
        ];
        let tris = ear_clip(&l);
        assert_eq!(tris.len(), 4);
        let total: f64 = tris
            .iter()
            .map(|t| ((l[t[1]] - l[t[0]]).perp_dot(l[t[2]] - l[t[0]])).abs() / 2.0)
            .sum();
        assert!((total - 3.0).abs() < 1e-12);
    }

    #[test]
    fn non_finite_points_draw_nothing() {
        let mut mesh = Mesh::new();
        mesh.polyline(
            &[DVec2::ZERO, DVec2::new(f64::NAN, 1.0)],
            2.0,
            Color32::RED,
            false,
        );
        mesh.convex(
            &[DVec2::ZERO, DVec2::X, DVec2::new(f64::INFINITY, 0.0)],
            Color32::RED,
        );
        assert!(mesh.vertices.is_empty() && mesh.indices.is_empty());
    }
}
