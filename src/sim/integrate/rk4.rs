//! Fixed-step classical RK4, the reference method (docs/model.md#integrator).

use super::{axpy, finite, Dense, IntegrationError, IntegrationStats, OdeSystem};

pub(super) fn rk4<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    t_start: f64,
    y0: [f64; N],
    t_end: f64,
    h_nominal: f64,
    check: &mut impl FnMut(f64, &[f64; N]) -> Result<(), String>,
    on_step: &mut impl FnMut(&Dense<N>),
) -> Result<IntegrationStats, IntegrationError> {
    let mut st = IntegrationStats::default();
    let mut t = t_start;
    let mut y = y0;
    let mut f = sys.rhs(t, &y);
    st.rhs_evals += 1;
    // Steps are counted, not accumulated, so that t stays on the grid t_start + n h.
    let mut n: u64 = 0;
    while t < t_end {
        let t_next = (t_start + (n + 1) as f64 * h_nominal).min(t_end);
        let h = t_next - t;
        let k1 = f;
        let k2 = sys.rhs(t + 0.5 * h, &axpy(&y, 0.5 * h, &[(1.0, &k1)]));
        let k3 = sys.rhs(t + 0.5 * h, &axpy(&y, 0.5 * h, &[(1.0, &k2)]));
        let k4 = sys.rhs(t + h, &axpy(&y, h, &[(1.0, &k3)]));
        let y1 = axpy(
            &y,
            h / 6.0,
            &[(1.0, &k1), (2.0, &k2), (2.0, &k3), (1.0, &k4)],
        );
        if !finite(&y1) {
            return Err(IntegrationError::NonFinite { time_s: t_next });
        }
        let f1 = sys.rhs(t_next, &y1);
        st.rhs_evals += 4;
        st.steps += 1;
        let mut d = Dense {
            t0: t,
            h,
            y0: y,
            r2: [0.0; N],
            r3: [0.0; N],
            r4: [0.0; N],
            r5: [0.0; N],
        };
        for i in 0..N {
            let dy = y1[i] - y[i];
            d.r2[i] = dy;
            d.r3[i] = h * f[i] - dy;
            d.r4[i] = 2.0 * dy - h * f[i] - h * f1[i];
        }
        on_step(&d);
        check(t_next, &y1).map_err(|reason| IntegrationError::Check {
            time_s: t_next,
            reason,
        })?;
        t = t_next;
        y = y1;
        f = f1;
        n += 1;
    }
    Ok(st)
}
