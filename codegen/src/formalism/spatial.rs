//! Small 3-vectors and 3x3 matrices over any [`Real`]: just what the recursions need.
use super::real::Real;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vec3<S>(pub [S; 3]);

/// Row-major 3x3 matrix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mat3<S>(pub [[S; 3]; 3]);

impl<S: Real> Vec3<S> {
    pub fn zero() -> Self {
        Vec3([S::zero(); 3])
    }
    pub fn from_f64(v: [f64; 3]) -> Self {
        Vec3(v.map(S::from_f64))
    }
    pub fn add(self, o: Self) -> Self {
        Vec3([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2]])
    }
    pub fn sub(self, o: Self) -> Self {
        Vec3([self.0[0] - o.0[0], self.0[1] - o.0[1], self.0[2] - o.0[2]])
    }
    pub fn neg(self) -> Self {
        Vec3(self.0.map(|x| -x))
    }
    pub fn scale(self, s: S) -> Self {
        Vec3(self.0.map(|x| x * s))
    }
    pub fn dot(self, o: Self) -> S {
        self.0[0] * o.0[0] + self.0[1] * o.0[1] + self.0[2] * o.0[2]
    }
    pub fn cross(self, o: Self) -> Self {
        let (a, b) = (self.0, o.0);
        Vec3([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])
    }
    /// The cross-product matrix [v]x, so that [v]x w = v x w.
    pub fn skew(self) -> Mat3<S> {
        let [x, y, z] = self.0;
        let o = S::zero();
        Mat3([[o, -z, y], [z, o, -x], [-y, x, o]])
    }
}

impl<S: Real> Mat3<S> {
    pub fn identity() -> Self {
        let (o, l) = (S::zero(), S::one());
        Mat3([[l, o, o], [o, l, o], [o, o, l]])
    }
    pub fn mul_vec(&self, v: Vec3<S>) -> Vec3<S> {
        let m = &self.0;
        Vec3([0, 1, 2].map(|i| m[i][0] * v.0[0] + m[i][1] * v.0[1] + m[i][2] * v.0[2]))
    }
    /// M^T v.
    pub fn tr_mul_vec(&self, v: Vec3<S>) -> Vec3<S> {
        let m = &self.0;
        Vec3([0, 1, 2].map(|j| m[0][j] * v.0[0] + m[1][j] * v.0[1] + m[2][j] * v.0[2]))
    }
    pub fn mul(&self, o: &Self) -> Self {
        let (a, b) = (&self.0, &o.0);
        Mat3([0, 1, 2].map(|i| [0, 1, 2].map(|j| a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j])))
    }
    pub fn transpose(&self) -> Self {
        let m = &self.0;
        Mat3([0, 1, 2].map(|i| [0, 1, 2].map(|j| m[j][i])))
    }
    pub fn add(&self, o: &Self) -> Self {
        Mat3([0, 1, 2].map(|i| [0, 1, 2].map(|j| self.0[i][j] + o.0[i][j])))
    }
    pub fn sub(&self, o: &Self) -> Self {
        Mat3([0, 1, 2].map(|i| [0, 1, 2].map(|j| self.0[i][j] - o.0[i][j])))
    }
    pub fn scale(&self, s: S) -> Self {
        Mat3(self.0.map(|r| r.map(|x| x * s)))
    }
    /// (R32 - R23, R13 - R31, R21 - R12) / 2: the rotation vector of R to first order.
    pub fn vee_skew(&self) -> Vec3<S> {
        let (m, h) = (&self.0, S::from_f64(0.5));
        Vec3([(m[2][1] - m[1][2]) * h, (m[0][2] - m[2][0]) * h, (m[1][0] - m[0][1]) * h])
    }
    /// A with d/dt vee_skew(R) = A w when R' = R [w]x (w in the rotated frame): its column k
    /// is vee_skew(R [e_k]x), since vee_skew is linear.
    pub fn vee_skew_rate(&self) -> Mat3<S> {
        let unit = |k: usize| Vec3([0, 1, 2].map(|i| if i == k { S::one() } else { S::zero() }));
        let cols: Vec<Vec3<S>> = (0..3).map(|k| self.mul(&unit(k).skew()).vee_skew()).collect();
        Mat3([0, 1, 2].map(|i| [cols[0].0[i], cols[1].0[i], cols[2].0[i]]))
    }
    /// Rotation by `angle` about a unit axis (Rodrigues). Elementary axes give the familiar
    /// sparse matrices because the expression graph drops the zero terms.
    pub fn rotation(axis: [f64; 3], angle: S) -> Self {
        let (s, c) = (angle.sin(), angle.cos());
        match axis {
            [1.0, 0.0, 0.0] => rot_x(s, c),
            [0.0, 1.0, 0.0] => rot_y(s, c),
            [0.0, 0.0, 1.0] => rot_z(s, c),
            _ => {
                let k = Vec3::from_f64(axis).skew();
                Mat3::identity().add(&k.scale(s)).add(&k.mul(&k).scale(S::one() - c))
            }
        }
    }
}

fn rot_x<S: Real>(s: S, c: S) -> Mat3<S> {
    let (o, l) = (S::zero(), S::one());
    Mat3([[l, o, o], [o, c, -s], [o, s, c]])
}
fn rot_y<S: Real>(s: S, c: S) -> Mat3<S> {
    let (o, l) = (S::zero(), S::one());
    Mat3([[c, o, s], [o, l, o], [-s, o, c]])
}
fn rot_z<S: Real>(s: S, c: S) -> Mat3<S> {
    let (o, l) = (S::zero(), S::one());
    Mat3([[c, -s, o], [s, c, o], [o, o, l]])
}
