//! CMA-ES (Hansen's (μ/μ_w, λ) evolution strategy with rank-one and rank-μ covariance updates
//! and cumulative step-size adaptation), in the normalised space; every generation is one
//! parallel batch. Restarts with a doubled population when the step size collapses.

use nalgebra::{DMatrix, DVector};
use rand::Rng;
use rand_xoshiro::Xoshiro256PlusPlus;

use super::{Driver, Optimiser, Stop};

/// CMA-ES with IPOP restarts, in the normalised space; one generation per batch.
pub struct CmaEs {
    dim: usize,
    lambda0: usize,
}

impl CmaEs {
    /// Initial population λ0 = 4 + ⌊3 ln n⌋ for `dim` = n variables (Hansen's default).
    pub fn new(dim: usize) -> Self {
        CmaEs {
            dim,
            lambda0: 4 + (3.0 * (dim as f64).ln()).floor() as usize,
        }
    }
}

/// A standard normal draw (Box–Muller).
pub fn normal(rng: &mut Xoshiro256PlusPlus) -> f64 {
    let u1: f64 = rng.random::<f64>().max(1e-300);
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

impl Optimiser for CmaEs {
    fn name(&self) -> &'static str {
        "cmaes"
    }

    fn run(&mut self, driver: &mut Driver, rng: &mut Xoshiro256PlusPlus) -> Result<(), Stop> {
        let n = self.dim;
        let nf = n as f64;
        let mut lambda = self.lambda0;
        let mut start = DVector::from_element(n, 0.5);
        loop {
            let mu = lambda / 2;
            let raw: Vec<f64> = (0..mu)
                .map(|i| ((mu as f64) + 0.5).ln() - ((i + 1) as f64).ln())
                .collect();
            let sw: f64 = raw.iter().sum();
            let w: Vec<f64> = raw.iter().map(|v| v / sw).collect();
            let mueff = 1.0 / w.iter().map(|v| v * v).sum::<f64>();
            let cc = (4.0 + mueff / nf) / (nf + 4.0 + 2.0 * mueff / nf);
            let cs = (mueff + 2.0) / (nf + mueff + 5.0);
            let c1 = 2.0 / ((nf + 1.3).powi(2) + mueff);
            let cmu =
                (1.0 - c1).min(2.0 * (mueff - 2.0 + 1.0 / mueff) / ((nf + 2.0).powi(2) + mueff));
            let damps = 1.0 + 2.0 * (((mueff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + cs;
            let chin = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
            let mut m = start.clone();
            let mut sigma = 0.3;
            let mut pc = DVector::zeros(n);
            let mut ps = DVector::zeros(n);
            let mut c = DMatrix::<f64>::identity(n, n);
            let mut gen = 0usize;
            loop {
                gen += 1;
                let eig = c.clone().symmetric_eigen();
                let d: DVector<f64> = eig.eigenvalues.map(|v| v.max(1e-20).sqrt());
                let b = eig.eigenvectors;
                let zs: Vec<DVector<f64>> = (0..lambda)
                    .map(|_| DVector::from_iterator(n, (0..n).map(|_| normal(rng))))
                    .collect();
                let ys: Vec<DVector<f64>> = zs.iter().map(|z| &b * d.component_mul(z)).collect();
                let xs: Vec<Vec<f64>> = ys
                    .iter()
                    .map(|y| (&m + y * sigma).iter().copied().collect())
                    .collect();
                let costs = driver.evaluate(&xs)?;
                if costs.len() < lambda {
                    return Err(Stop::Budget);
                }
                let mut order: Vec<usize> = (0..lambda).collect();
                order.sort_by(|&i, &j| costs[i].total_cmp(&costs[j]).then(i.cmp(&j)));
                let mut yw = DVector::zeros(n);
                for (k, &i) in order.iter().take(mu).enumerate() {
                    yw += &ys[i] * w[k];
                }
                m += &yw * sigma;
                // C^(-1/2) y_w = B D^-1 Bᵀ y_w
                let inv_sqrt = &b * DMatrix::from_diagonal(&d.map(|v| 1.0 / v)) * b.transpose();
                ps = &ps * (1.0 - cs) + (&inv_sqrt * &yw) * (cs * (2.0 - cs) * mueff).sqrt();
                let hsig = ps.norm() / (1.0 - (1.0 - cs).powi(2 * gen as i32)).sqrt() / chin
                    < 1.4 + 2.0 / (nf + 1.0);
                let hs = if hsig { 1.0 } else { 0.0 };
                pc = &pc * (1.0 - cc) + &yw * (hs * (cc * (2.0 - cc) * mueff).sqrt());
                let mut rank_mu = DMatrix::zeros(n, n);
                for (k, &i) in order.iter().take(mu).enumerate() {
                    rank_mu += &ys[i] * ys[i].transpose() * w[k];
                }
                c = &c * (1.0 - c1 - cmu + (1.0 - hs) * c1 * cc * (2.0 - cc))
                    + &pc * pc.transpose() * c1
                    + rank_mu * cmu;
                c = (&c + c.transpose()) * 0.5;
                sigma *= ((cs / damps) * (ps.norm() / chin - 1.0)).exp();
                sigma = sigma.min(1.0);
                let spread = sigma * d.max();
                if spread < 1e-6 || !sigma.is_finite() {
                    break;
                }
            }
            // Restart (IPOP): a doubled population from the best point so far.
            lambda *= 2;
            if let Some((i, _)) = driver.best() {
                start = DVector::from_vec(driver.entries()[i].projected.clone());
            }
        }
    }
}
