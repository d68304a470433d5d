//! The dense output of an accepted step, shared by both integrators.

/// The dense output of one accepted step on `[t0, t0 + h]`:
/// `y(θ) = y0 + θ (r2 + (1 − θ)(r3 + θ (r4 + (1 − θ) r5)))`, θ = (t − t0)/h.
/// For DOPRI5 this is Hairer's 4th-order C¹ continuous extension; for RK4 it is the cubic
/// Hermite interpolant (r5 = 0). Both match y and y' at both ends of the step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dense<const N: usize> {
    /// Start of the step (s).
    pub t0: f64,
    /// Length of the step (s).
    pub h: f64,
    /// State at `t0`.
    pub y0: [f64; N],
    /// `y1 − y0`: the change of the state over the step.
    pub r2: [f64; N],
    /// Second coefficient of the interpolant (for Hermite, `h f0 − (y1 − y0)`).
    pub r3: [f64; N],
    /// Third coefficient (for Hermite, `2 (y1 − y0) − h (f0 + f1)`).
    pub r4: [f64; N],
    /// Fourth coefficient, the 4th-order term of DOPRI5's extension (0 for RK4).
    pub r5: [f64; N],
}

impl<const N: usize> Dense<N> {
    /// End of the step, `t0 + h` (s).
    pub fn t1(&self) -> f64 {
        self.t0 + self.h
    }

    /// Interpolated state at θ ∈ [0, 1].
    #[inline(always)]
    pub fn state(&self, th: f64) -> [f64; N] {
        std::array::from_fn(|i| self.state_of(th, i))
    }

    /// Component `i` of [`Self::state`] alone (the same expression, the same bits).
    #[inline(always)]
    pub fn state_of(&self, th: f64, i: usize) -> f64 {
        let th1 = 1.0 - th;
        let g = self.r3[i] + th * (self.r4[i] + th1 * self.r5[i]);
        self.y0[i] + th * (self.r2[i] + th1 * g)
    }

    /// Time derivative of the interpolant at θ.
    #[inline(always)]
    pub fn derivative(&self, th: f64) -> [f64; N] {
        std::array::from_fn(|i| self.derivative_of(th, i))
    }

    /// Component `i` of [`Self::derivative`] alone (the same expression, the same bits).
    #[inline(always)]
    pub fn derivative_of(&self, th: f64, i: usize) -> f64 {
        let th1 = 1.0 - th;
        let g = self.r3[i] + th * (self.r4[i] + th1 * self.r5[i]);
        let gp = self.r4[i] + (th1 - th) * self.r5[i];
        (self.r2[i] + (th1 - th) * g + th * th1 * gp) / self.h
    }

    // Inlined, as the polynomials built from it, so that a run's AVX2 path compiles them
    // with AVX2 (out of line they would stay baseline).
    #[inline(always)]
    fn combine(&self, c: &[f64; N]) -> [f64; 5] {
        let mut s = [0.0; 5];
        for i in 0..N {
            if c[i] != 0.0 {
                s[0] += c[i] * self.y0[i];
                s[1] += c[i] * self.r2[i];
                s[2] += c[i] * self.r3[i];
                s[3] += c[i] * self.r4[i];
                s[4] += c[i] * self.r5[i];
            }
        }
        s
    }

    /// Power-basis coefficients (ascending in θ, degree 4) of `Σ c_i y_i(θ)`.
    #[inline(always)]
    pub fn value_poly(&self, c: &[f64; N]) -> [f64; 5] {
        let [s1, s2, s3, s4, s5] = self.combine(c);
        [s1, s2 + s3, -s3 + s4 + s5, -s4 - 2.0 * s5, s5]
    }

    /// [`Self::value_poly`] of the four combinations `y_0 + a_i y_1 + b_i y_2` (the wheel
    /// displacements `Z + a θ + b φ`), coefficient-major (`[j][i]`: θ^j of combination i) so
    /// that each line is one 4-wide operation. With every `a_i`, `b_i` nonzero these are the
    /// sums of `Self::combine` in the same order (`0 + 1·x = x`), so the same values.
    #[inline(always)]
    pub fn value_polys4(&self, a: &[f64; 4], b: &[f64; 4]) -> [[f64; 4]; 5] {
        // A function, not a closure: a closure is compiled for the features of the function
        // it is written in, and left out of line it would stay baseline in a run's AVX2 path.
        #[inline(always)]
        fn comb<const N: usize>(r: &[f64; N], a: &[f64; 4], b: &[f64; 4]) -> [f64; 4] {
            let mut o = [0.0; 4];
            for i in 0..4 {
                o[i] = r[0] + a[i] * r[1] + b[i] * r[2];
            }
            o
        }
        let (s1, s2, s3, s4, s5) = (
            comb(&self.y0, a, b),
            comb(&self.r2, a, b),
            comb(&self.r3, a, b),
            comb(&self.r4, a, b),
            comb(&self.r5, a, b),
        );
        let mut p = [[0.0; 4]; 5];
        for i in 0..4 {
            p[0][i] = s1[i];
            p[1][i] = s2[i] + s3[i];
            p[2][i] = -s3[i] + s4[i] + s5[i];
            p[3][i] = -s4[i] - 2.0 * s5[i];
            p[4][i] = s5[i];
        }
        p
    }

    /// Power-basis coefficients (ascending in θ, degree 3) of `d/dt Σ c_i y_i` (per second).
    #[inline(always)]
    pub fn rate_poly(&self, c: &[f64; N]) -> [f64; 4] {
        let [_, s2, s3, s4, s5] = self.combine(c);
        let ih = 1.0 / self.h;
        [
            (s2 + s3) * ih,
            (-2.0 * s3 + 2.0 * s4 + 2.0 * s5) * ih,
            (-3.0 * s4 - 6.0 * s5) * ih,
            4.0 * s5 * ih,
        ]
    }
}
