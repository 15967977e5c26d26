//! glTF animations as plain data, and their samplers' interpolation (glTF 2.0 section
//! 3.11 and Appendix C): what a channel animates, and the value it gives at a time.
//!
//! Conventions, as the specification gives them: a time before the first key gives the
//! first key's value and a time after the last the last's (no extrapolation); STEP holds
//! a key's value until the next key; LINEAR interpolates component-wise, except
//! rotations, which are slerped along the shorter arc; CUBICSPLINE stores per key an
//! in-tangent, the value and an out-tangent, and interpolates with the Hermite basis,
//! the tangents scaled by the interval's length. Rotations come out normalised.

use serde::{Deserialize, Serialize};

/// One animation of the file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Animation {
    /// Name from the file.
    pub name: Option<String>,
    /// Its channels that phong could read (the others were skipped with a warning).
    pub channels: Vec<Channel>,
}

impl Animation {
    /// The time of the last key of any channel, in seconds (0 without channels).
    #[must_use]
    pub fn duration_s(&self) -> f32 {
        self.channels
            .iter()
            .filter_map(|c| c.sampler.times_s.last().copied())
            .fold(0.0, f32::max)
    }
}

/// What a channel animates, and how.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Channel {
    /// The animated property.
    pub target: AnimationTarget,
    /// Its keys.
    pub sampler: Sampler,
}

/// The property a channel animates.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum AnimationTarget {
    /// A node's transform or morph weights.
    Node {
        /// The node's index in the file.
        node: usize,
        /// Which of its properties.
        property: NodeProperty,
    },
    /// A KHR_animation_pointer JSON pointer (`/materials/0/emissiveFactor`, ...).
    Pointer {
        /// The pointer.
        pointer: String,
    },
}

/// A node property a channel can animate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NodeProperty {
    /// Translation (3 floats).
    Translation,
    /// Rotation, a unit quaternion `x, y, z, w` (4 floats).
    Rotation,
    /// Scale (3 floats).
    Scale,
    /// Morph target weights (one float per target).
    Weights,
}

impl NodeProperty {
    /// Floats a value has (`None` for weights: one per morph target of the mesh).
    #[must_use]
    pub fn components(self) -> Option<usize> {
        match self {
            NodeProperty::Translation | NodeProperty::Scale => Some(3),
            NodeProperty::Rotation => Some(4),
            NodeProperty::Weights => None,
        }
    }
}

impl Channel {
    /// Why the channel cannot be sampled, if it cannot: its keys ([`Sampler::check`]), or
    /// values that are not as wide as the property they animate.
    pub fn check(&self) -> Result<(), String> {
        self.sampler.check()?;
        if let Some(n) = self.target.property().and_then(|p| p.components())
            && self.sampler.components != n
        {
            return Err(format!(
                "its values have {} components, {n} expected",
                self.sampler.components
            ));
        }
        Ok(())
    }
}

/// How a sampler interpolates between keys.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Interpolation {
    /// The key's value until the next key.
    Step,
    /// Straight lines (slerp for rotations).
    Linear,
    /// Cubic Hermite splines with tangents per key.
    CubicSpline,
}

/// A sampler's keys: times and values, `components` floats a value.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sampler {
    /// How it interpolates.
    pub interpolation: Interpolation,
    /// Key times in seconds, finite, non-negative and increasing.
    pub times_s: Vec<f32>,
    /// Floats a value (3 for a translation, 4 for a rotation, the target count for
    /// weights).
    pub components: usize,
    /// Values, key by key: `components` floats each; for CUBICSPLINE three groups a key
    /// (in-tangent, value, out-tangent).
    pub values: Vec<f32>,
    /// Whether the values are rotations (slerped and normalised).
    pub rotation: bool,
}

impl Sampler {
    /// Why the keys cannot be sampled, if they cannot: no keys, times that are not
    /// finite, negative or increasing, or a value count that does not match.
    pub fn check(&self) -> Result<(), String> {
        if self.times_s.is_empty() {
            return Err("it has no keys".to_owned());
        }
        if self.components == 0 {
            return Err("its values have no components".to_owned());
        }
        if self.rotation && self.components != 4 {
            return Err(format!(
                "a rotation has 4 components, not {}",
                self.components
            ));
        }
        if let Some((i, t)) = self
            .times_s
            .iter()
            .enumerate()
            .find(|(_, t)| !t.is_finite() || **t < 0.0)
        {
            return Err(format!(
                "key {i}'s time {t} is not a finite time of 0 or more"
            ));
        }
        if let Some(i) = (1..self.times_s.len()).find(|&i| self.times_s[i] <= self.times_s[i - 1]) {
            return Err(format!(
                "key times do not increase: key {i} at {} s follows {} s",
                self.times_s[i],
                self.times_s[i - 1]
            ));
        }
        let groups = if self.interpolation == Interpolation::CubicSpline {
            3
        } else {
            1
        };
        let expected = self.times_s.len() * groups * self.components;
        if self.values.len() != expected {
            return Err(format!(
                "{} values for {} keys of {} components ({expected} expected)",
                self.values.len(),
                self.times_s.len(),
                self.components
            ));
        }
        if self.values.iter().any(|v| !v.is_finite()) {
            return Err("a value is not finite".to_owned());
        }
        Ok(())
    }

    /// The value of key `k` (for CUBICSPLINE group 1 of 3: the value, not a tangent).
    fn key(&self, k: usize, group: usize) -> &[f32] {
        let groups = if self.interpolation == Interpolation::CubicSpline {
            3
        } else {
            1
        };
        let start = (k * groups + group) * self.components;
        &self.values[start..start + self.components]
    }

    /// The value at `time_s` (`components` floats). The keys must pass [`Self::check`].
    #[must_use]
    pub fn sample(&self, time_s: f32) -> Vec<f32> {
        let value = if self.interpolation == Interpolation::CubicSpline {
            1
        } else {
            0
        };
        let times = &self.times_s;
        let last = times.len() - 1;
        if time_s.is_nan() || time_s <= times[0] {
            return self.finish(self.key(0, value).to_vec());
        }
        if time_s >= times[last] {
            return self.finish(self.key(last, value).to_vec());
        }
        // times[k] <= time_s < times[k + 1].
        let k = times.partition_point(|&t| t <= time_s) - 1;
        let dt = times[k + 1] - times[k];
        let s = (time_s - times[k]) / dt;
        let out = match self.interpolation {
            Interpolation::Step => self.key(k, 0).to_vec(),
            Interpolation::Linear if self.rotation => slerp(self.key(k, 0), self.key(k + 1, 0), s),
            Interpolation::Linear => self
                .key(k, 0)
                .iter()
                .zip(self.key(k + 1, 0))
                .map(|(a, b)| a + (b - a) * s)
                .collect(),
            Interpolation::CubicSpline => {
                let (s2, s3) = (s * s, s * s * s);
                let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
                let h10 = s3 - 2.0 * s2 + s;
                let h01 = -2.0 * s3 + 3.0 * s2;
                let h11 = s3 - s2;
                let (v0, out0) = (self.key(k, 1), self.key(k, 2));
                let (in1, v1) = (self.key(k + 1, 0), self.key(k + 1, 1));
                (0..self.components)
                    .map(|c| h00 * v0[c] + h10 * dt * out0[c] + h01 * v1[c] + h11 * dt * in1[c])
                    .collect()
            }
        };
        self.finish(out)
    }

    /// Rotations normalised; other values as they are.
    fn finish(&self, mut value: Vec<f32>) -> Vec<f32> {
        if self.rotation {
            let norm = value.iter().map(|c| c * c).sum::<f32>().sqrt();
            if norm > 0.0 {
                value.iter_mut().for_each(|c| *c /= norm);
            }
        }
        value
    }
}

/// Spherical interpolation of unit quaternions `a` to `b` along the shorter arc.
fn slerp(a: &[f32], b: &[f32], s: f32) -> Vec<f32> {
    let qa = glam::Quat::from_xyzw(a[0], a[1], a[2], a[3]).normalize();
    let qb = glam::Quat::from_xyzw(b[0], b[1], b[2], b[3]).normalize();
    // glam's slerp takes the shorter arc (it negates b when the dot is negative).
    qa.slerp(qb, s).to_array().to_vec()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sampler(interpolation: Interpolation, times: &[f32], values: &[f32], n: usize) -> Sampler {
        Sampler {
            interpolation,
            times_s: times.to_vec(),
            components: n,
            values: values.to_vec(),
            rotation: false,
        }
    }

    #[test]
    fn step_holds_each_key_and_the_ends_clamp() {
        let s = sampler(
            Interpolation::Step,
            &[1.0, 2.0, 3.0],
            &[10.0, 20.0, 30.0],
            1,
        );
        s.check().expect("legal");
        assert_eq!(s.sample(0.0), [10.0]);
        assert_eq!(s.sample(1.999), [10.0]);
        assert_eq!(s.sample(2.0), [20.0]);
        assert_eq!(s.sample(2.5), [20.0]);
        assert_eq!(s.sample(9.0), [30.0]);
    }

    #[test]
    fn linear_is_component_wise() {
        let s = sampler(
            Interpolation::Linear,
            &[0.0, 2.0],
            &[0.0, 1.0, 4.0, -1.0],
            2,
        );
        assert_eq!(s.sample(0.5), [1.0, 0.5]);
        assert_eq!(s.sample(1.0), [2.0, 0.0]);
    }

    #[test]
    fn linear_rotations_slerp_along_the_shorter_arc() {
        let half = std::f32::consts::FRAC_1_SQRT_2;
        // Identity to 90 degrees about z, the second key given as its negation (the same
        // rotation): half way is 45 degrees about z, not the long way round.
        let mut s = sampler(
            Interpolation::Linear,
            &[0.0, 1.0],
            &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, -half, -half],
            4,
        );
        s.rotation = true;
        let q = s.sample(0.5);
        let angle = 2.0 * q[3].abs().acos();
        assert!((angle - std::f32::consts::FRAC_PI_4).abs() < 1e-5, "{q:?}");
        assert!((q.iter().map(|c| c * c).sum::<f32>() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn cubic_spline_uses_the_hermite_basis_with_scaled_tangents() {
        // Keys (in, value, out): at t = 0 value 0 out-tangent 1; at t = 2 in-tangent 1
        // value 2. With both tangents 1 over an interval of 2 the curve is the line
        // v = t (the Hermite form of a straight line): 0.5 at t = 0.5.
        let s = sampler(
            Interpolation::CubicSpline,
            &[0.0, 2.0],
            &[9.0, 0.0, 1.0, 1.0, 2.0, 9.0],
            1,
        );
        s.check().expect("legal");
        assert!((s.sample(0.5)[0] - 0.5).abs() < 1e-6);
        assert!((s.sample(1.5)[0] - 1.5).abs() < 1e-6);
        // Zero tangents: the smoothstep 3s^2 - 2s^3 between the values.
        let s = sampler(
            Interpolation::CubicSpline,
            &[0.0, 1.0],
            &[0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
            1,
        );
        assert!((s.sample(0.25)[0] - 0.15625).abs() < 1e-6);
        // The ends give the values, not the tangents.
        assert_eq!(s.sample(-1.0), [0.0]);
        assert_eq!(s.sample(5.0), [1.0]);
    }

    #[test]
    fn bad_keys_are_named() {
        let s = sampler(Interpolation::Linear, &[0.0, 1.0, 1.0], &[0.0; 3], 1);
        assert!(s.check().expect_err("refused").contains("do not increase"));
        let s = sampler(Interpolation::Linear, &[-1.0], &[0.0], 1);
        assert!(
            s.check()
                .expect_err("refused")
                .contains("finite time of 0 or more")
        );
        let s = sampler(Interpolation::Linear, &[f32::NAN], &[0.0], 1);
        assert!(s.check().is_err());
        let s = sampler(Interpolation::CubicSpline, &[0.0, 1.0], &[0.0; 2], 1);
        assert!(s.check().expect_err("refused").contains("6 expected"));
        let s = sampler(Interpolation::Step, &[], &[], 1);
        assert!(s.check().expect_err("refused").contains("no keys"));
        let mut s = sampler(Interpolation::Linear, &[0.0, 1.0], &[0.0; 6], 3);
        s.rotation = true;
        assert!(s.check().expect_err("refused").contains("4 components"));
    }
}
