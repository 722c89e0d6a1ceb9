//! The pair terms of the neighbour loop (`sph_kernel::terms`), the Wendland C2 kernel and the
//! Tait equation of state, each against the formula of SPEC 1.1-1.6 written out here from the
//! specification (in a different arithmetic: the radial derivative `dW/dr` times the unit vector
//! instead of the kernel's `F r_ab`, `powi` instead of repeated squaring), for a few fixed pairs.
//!
//! Tolerance: relative 1e-12 in f64. The loop's arithmetic order may change (reciprocals
//! instead of divisions, reassociated products), which moves results by a few ulps (1e-16
//! relative per operation, some twenty operations): 1e-12 allows that and nothing physical. Each
//! physically wrong variant of a term (a missing factor, a wrong sign, a wrong exponent) is off
//! by far more than 1e-12.

use core::f64::consts::PI;
use sph_kernel::eos::{Tait, GAMMA};
use sph_kernel::simd::One;
use sph_kernel::terms::{
    continuity, pressure, ArtificialViscosity, DiffusionTerm, FourtakasDiffusion, MolteniDiffusion,
    MorrisViscosity, Neighbour, NoDiffusion, NoViscosity, NoXsph, Own, Pair, ViscosityTerm, Xsph,
    XsphTerm,
};
use sph_kernel::wendland::WendlandC2;

const REL: f64 = 1e-12;

/// `a` equals `b` to the relative tolerance (absolute against `scale` when `b` is near zero).
#[track_caller]
fn close(a: f64, b: f64, scale: f64, what: &str) {
    let tol = REL * b.abs().max(scale);
    assert!(
        (a - b).abs() <= tol,
        "{what}: got {a:e}, expected {b:e} (difference {:e}, tolerance {tol:e})",
        a - b
    );
}

// ---------------------------------------------------------------------------------------------
// The kernel (SPEC 1.1), from its definition.
// ---------------------------------------------------------------------------------------------

/// `W(r, h) = 7/(4 pi h^2) (1 - q/2)^4 (2q + 1)` for `q = r/h <= 2`, else 0.
fn w_spec(r: f64, h: f64) -> f64 {
    let q = r / h;
    if q > 2.0 {
        return 0.0;
    }
    7.0 / (4.0 * PI * h * h) * (1.0 - q / 2.0).powi(4) * (2.0 * q + 1.0)
}

/// `dW/dr = -(5 a_D / h) q (1 - q/2)^3`.
fn dw_dr_spec(r: f64, h: f64) -> f64 {
    let q = r / h;
    -(5.0 * 7.0 / (4.0 * PI * h * h) / h) * q * (1.0 - q / 2.0).powi(3)
}

#[test]
fn wendland_value_at_the_centre_is_its_normalisation() {
    // W(0) = a_D = 7/(4 pi h^2): for h = 0.01 m, 5570.4230 1/m^2 (7/(4 pi) = 0.557042300...).
    let h = 0.01;
    let k = WendlandC2::<f64>::new(h);
    close(k.w(0.0), 5570.423008216337, 1.0, "W(0), h = 0.01");
    close(k.w(0.0), 7.0 / (4.0 * PI * h * h), 1.0, "W(0) = a_D");
    // A hand value off the centre: q = 1, W = a_D (1/2)^4 3 = 3 a_D / 16.
    close(k.w(h), 3.0 / 16.0 * 5570.423008216337, 1.0, "W(h)");
    assert_eq!(k.h, h);
    close(
        k.support2,
        4.0 * h * h,
        1e-12,
        "support radius squared (2h)^2",
    );
}

#[test]
fn wendland_values_and_gradients_follow_the_formula() {
    for &h in &[0.013, 0.0195, 0.5] {
        let k = WendlandC2::<f64>::new(h);
        let scale = 7.0 / (4.0 * PI * h * h) * 1e-6;
        for &q in &[0.0, 0.1, 0.37, 0.5, 1.0, 1.3, 1.77, 1.999] {
            let r = q * h;
            let w = w_spec(r, h);
            close(k.w(r), w, scale, "w(r)");
            let (w2, f) = k.w_and_f(r);
            close(w2, w, scale, "w_and_f(r).0");
            // F r is dW/dr (checked away from r = 0, where both vanish).
            let fscale = scale / (h * h);
            if q > 0.0 {
                close(f * r, dw_dr_spec(r, h), fscale * h, "F r = dW/dr");
                close(k.f(r) * r, dw_dr_spec(r, h), fscale * h, "f(r) r = dW/dr");
            } else {
                // F(0) = -5 a_D / h^2 (the limit of (dW/dr)/r).
                close(f, -5.0 * 7.0 / (4.0 * PI * h.powi(4)), fscale, "F(0)");
            }
            let kq = k.q(r);
            close(kq, q, 1e-15, "q = r/h");
            let (t, f2) = k.t_and_f(kq);
            close(t, 1.0 - q / 2.0, 1e-15, "t = 1 - q/2");
            close(f2, f, fscale, "t_and_f(q).1 = F");
            close(k.w_qt(kq, t), w, scale, "w_qt(q, t)");
        }
        // Outside the support: zero.
        assert_eq!(k.w(2.0 * h * 1.0001), 0.0);
        assert_eq!(k.w(3.0 * h), 0.0);
    }
}

// ---------------------------------------------------------------------------------------------
// The equation of state (SPEC 1.4).
// ---------------------------------------------------------------------------------------------

#[test]
fn tait_pressure_is_b_times_the_seventh_power_minus_one() {
    assert_eq!(GAMMA, 7);
    let (rho0, c_s) = (1000.0, 17.155);
    let eos = Tait::<f64>::new(rho0, c_s);
    let b = c_s * c_s * rho0 / 7.0;
    close(eos.b, b, 0.0, "B = c_s^2 rho0 / 7");
    assert_eq!((eos.rho0, eos.c_s), (rho0, c_s));
    for &rho in &[985.0, 999.0, 1000.0, 1001.3, 1010.0, 1033.0] {
        let p: f64 = b * ((rho / rho0).powi(7) - 1.0);
        // Scale: B times the rounding of (rho/rho0)^7.
        close(eos.pressure(rho), p, b * 1e-3, &format!("P({rho})"));
    }
    // A hand value: 1 % compression gives B (1.01^7 - 1) = 0.0721353... B.
    close(
        eos.pressure(1010.0),
        0.072_135_352_107_010_05 * b,
        0.0,
        "P(1.01 rho0)",
    );
}

#[test]
fn tait_inverse_and_hydrostatic_start() {
    let (rho0, c_s, g) = (1000.0, 17.155, 9.81);
    let eos = Tait::<f64>::new(rho0, c_s);
    let b = c_s * c_s * rho0 / 7.0;
    // Two Newton steps from a start off by a relative d leave an error of about 10 d^4: within
    // 1e-12 for |d| <= 1e-4 (a ghost's start, the density of its fluid particle, is that close:
    // rho0 g 2h / (7 B) ~ 3e-4 at h = 0.02 m).
    for &(p, d) in &[(0.0, 1e-4), (500.0, -1e-4), (2943.0, 5e-5), (-200.0, -3e-5)] {
        // The density whose pressure is p: rho0 (1 + p/B)^(1/7).
        let exact: f64 = rho0 * (1.0 + p / b).powf(1.0 / 7.0);
        let got = eos.density_near(p, exact * (1.0 + d));
        close(got, exact, rho0, &format!("density for P = {p}"));
        // From 1 % off, still within 1e-6 (the convergence is not a fluke of a close start).
        let far = eos.density_near(p, exact * 1.01);
        assert!(
            (far - exact).abs() < 1e-6 * exact,
            "P = {p}: {far} from 1 % off"
        );
    }
    for &depth in &[0.0, 0.05, 0.3] {
        // P7, consistent form: rho0 (1 + 7 g depth / c_s^2)^(1/7).
        let exact: f64 = rho0 * (1.0 + 7.0 * g * depth / (c_s * c_s)).powf(1.0 / 7.0);
        close(
            Tait::<f64>::hydrostatic_density(rho0, c_s, g, depth),
            exact,
            rho0,
            "hydrostatic density",
        );
    }
}

// ---------------------------------------------------------------------------------------------
// The pair terms (SPEC 1.2, 1.3, 1.6).
// ---------------------------------------------------------------------------------------------

/// A particle a and a neighbour b, in plain numbers.
#[derive(Clone, Copy)]
struct Case {
    h: f64,
    m_b: f64,
    a: (f64, f64, f64, f64, f64, f64), // x, y, vx, vy, rho, p
    b: (f64, f64, f64, f64, f64, f64),
}

/// Three pairs: approaching, receding, and one with a large tangential slip; densities and
/// pressures differ between a and b so that a sum cannot pass for a product or a swap.
const CASES: [Case; 3] = [
    Case {
        h: 0.0195,
        m_b: 0.2253,
        a: (0.3012, 0.1507, 0.31, -0.12, 1003.7, 640.0),
        b: (0.3170, 0.1391, -0.05, 0.21, 998.2, -310.0),
    },
    Case {
        h: 0.013,
        m_b: 0.1011,
        a: (1.0, 0.5, 0.4, 0.3, 1012.0, 1700.0),
        b: (0.9903, 0.4871, -0.2, -0.1, 1004.5, 540.0),
    },
    Case {
        h: 0.009,
        m_b: 0.0436,
        a: (0.0, 0.0, 1.7, 0.02, 995.0, -650.0),
        b: (0.0021, -0.0133, -0.4, 0.07, 1021.0, 2900.0),
    },
];

impl Case {
    fn kernel(&self) -> WendlandC2<f64> {
        WendlandC2::new(self.h)
    }

    fn own(&self) -> Own<One<f64>> {
        let (_, _, vx, vy, rho, p) = self.a;
        Own {
            rho: One(rho),
            p: One(p),
            vx: One(vx),
            vy: One(vy),
        }
    }

    /// r_ab, u_ab, |r_ab|.
    fn geometry(&self) -> ((f64, f64), (f64, f64), f64) {
        let (rx, ry) = (self.a.0 - self.b.0, self.a.1 - self.b.1);
        let (ux, uy) = (self.a.2 - self.b.2, self.a.3 - self.b.3);
        ((rx, ry), (ux, uy), rx.hypot(ry))
    }

    /// The pair as the loop builds it (`Pair::new`: the kernel's own q, t and F, and the
    /// pair's reciprocal denominators).
    fn pair(&self) -> Pair<One<f64>> {
        let ((rx, ry), _, _) = self.geometry();
        let (_, _, vx, vy, rho, p) = self.b;
        let b = Neighbour {
            rx: One(rx),
            ry: One(ry),
            r2: One(rx * rx + ry * ry),
            m: One(self.m_b),
            rho: One(rho),
            p: One(p),
            vx: One(vx),
            vy: One(vy),
        };
        Pair::new(&self.kernel(), &self.own(), &b)
    }

    /// grad_a W_ab = dW/dr r_ab / |r_ab| (SPEC 1.1).
    fn grad_w(&self) -> (f64, f64) {
        let ((rx, ry), _, r) = self.geometry();
        let d = dw_dr_spec(r, self.h);
        (d * rx / r, d * ry / r)
    }

    /// A typical size of each rate, for absolute tolerances of components near zero.
    fn grad_scale(&self) -> f64 {
        let (gx, gy) = self.grad_w();
        gx.hypot(gy) * self.m_b
    }
}

#[test]
fn every_case_is_a_pair_within_the_support() {
    for (i, c) in CASES.iter().enumerate() {
        let (_, _, r) = c.geometry();
        assert!(
            r > 0.1 * c.h && r < 2.0 * c.h,
            "case {i}: r/h = {}",
            r / c.h
        );
    }
    // Cases 0 and 1 approach (u_ab . r_ab < 0) and case 2 recedes, for the artificial viscosity.
    let ur = |c: &Case| {
        let ((rx, ry), (ux, uy), _) = c.geometry();
        ux * rx + uy * ry
    };
    assert!(ur(&CASES[0]) < 0.0 && ur(&CASES[1]) > 0.0 && ur(&CASES[2]) < 0.0);
}

#[test]
fn continuity_is_m_b_u_ab_dot_grad_w() {
    for (i, c) in CASES.iter().enumerate() {
        let (_, (ux, uy), _) = c.geometry();
        let (gx, gy) = c.grad_w();
        let expected = c.m_b * (ux * gx + uy * gy);
        let scale = c.grad_scale() * ux.hypot(uy);
        close(
            continuity(&c.pair()).0,
            expected,
            scale,
            &format!("case {i}"),
        );
    }
}

/// Runs an accumulating term from a non-zero start (a term must add, not overwrite) and returns
/// what it added.
fn added(start: (f64, f64), f: impl FnOnce(&mut (One<f64>, One<f64>))) -> (f64, f64) {
    let mut acc = (One(start.0), One(start.1));
    f(&mut acc);
    (acc.0 .0 - start.0, acc.1 .0 - start.1)
}

const START: (f64, f64) = (0.0037, -0.0125);

/// What a's rates get from a term that gives the pair's force (b gains it, a loses it).
fn on_a((x, y): (f64, f64)) -> (f64, f64) {
    (-x, -y)
}

#[test]
fn pressure_is_minus_m_b_p_sum_over_rho_product_grad_w() {
    for (i, c) in CASES.iter().enumerate() {
        let (gx, gy) = c.grad_w();
        let (pa, pb, ra, rb) = (c.a.5, c.b.5, c.a.4, c.b.4);
        let s = c.m_b * (pa + pb) / (ra * rb);
        let (ex, ey) = (-s * gx, -s * gy);
        let (fx, fy) = pressure(&c.own(), &c.pair());
        let got = on_a((fx.0, fy.0));
        let scale = (c.grad_scale() * (pa.abs() + pb.abs()) / (ra * rb)).max(1e-300);
        close(got.0, ex, scale, &format!("case {i}, x"));
        close(got.1, ey, scale, &format!("case {i}, y"));
    }
}

#[test]
fn morris_viscosity_is_the_spec_formula_with_its_denominator() {
    let nu = 1.0e-6;
    for (i, c) in CASES.iter().enumerate() {
        let eta2 = 0.01 * c.h * c.h;
        let term = MorrisViscosity { nu };
        let ((rx, ry), (ux, uy), r) = c.geometry();
        let (gx, gy) = c.grad_w();
        let (ra, rb) = (c.a.4, c.b.4);
        // mu = rho nu; visc = m_b (mu_a + mu_b) (r . grad W) / (rho_a rho_b (r^2 + eta^2)) u_ab
        let (mu_a, mu_b) = (ra * nu, rb * nu);
        let s = c.m_b * (mu_a + mu_b) * (rx * gx + ry * gy) / (ra * rb * (r * r + eta2));
        let (ex, ey) = (s * ux, s * uy);
        let got = on_a(added(START, |acc| term.add(&c.pair(), acc)));
        let scale = s.abs() * ux.hypot(uy);
        close(got.0, ex, scale, &format!("case {i}, x"));
        close(got.1, ey, scale, &format!("case {i}, y"));
        // The term damps the relative velocity: it points against u_ab.
        assert!(
            got.0 * ux + got.1 * uy < 0.0,
            "case {i}: viscosity not dissipative"
        );
    }
    assert_eq!(
        <MorrisViscosity<f64> as ViscosityTerm<f64>>::NAME,
        "laminar"
    );
}

#[test]
fn artificial_viscosity_acts_on_approaching_pairs_only() {
    let (alpha, c_s) = (0.02, 17.155);
    for (i, c) in CASES.iter().enumerate() {
        let eta2 = 0.01 * c.h * c.h;
        let term = ArtificialViscosity {
            alpha_c_h: alpha * c_s * c.h,
        };
        let ((rx, ry), (ux, uy), r) = c.geometry();
        let (gx, gy) = c.grad_w();
        let ur = ux * rx + uy * ry;
        let rho_bar = 0.5 * (c.a.4 + c.b.4);
        let pi_ab = if ur < 0.0 {
            -alpha * c_s * c.h * ur / (rho_bar * (r * r + eta2))
        } else {
            0.0
        };
        let (ex, ey) = (-c.m_b * pi_ab * gx, -c.m_b * pi_ab * gy);
        let got = on_a(added(START, |acc| term.add(&c.pair(), acc)));
        if ur < 0.0 {
            assert!(pi_ab > 0.0, "case {i}: Pi_ab > 0 for an approaching pair");
            let scale = (c.m_b * pi_ab * gx.hypot(gy)).abs();
            close(got.0, ex, scale, &format!("case {i}, x"));
            close(got.1, ey, scale, &format!("case {i}, y"));
        } else {
            assert_eq!(
                got,
                (0.0, 0.0),
                "case {i}: a receding pair gets no viscosity"
            );
        }
    }
    assert_eq!(
        <ArtificialViscosity<f64> as ViscosityTerm<f64>>::NAME,
        "artificial"
    );
}

#[test]
fn xsph_pulls_towards_the_neighbours_velocity() {
    for (i, c) in CASES.iter().enumerate() {
        let k = c.kernel();
        let (_, (ux, uy), r) = c.geometry();
        let rho_bar = 0.5 * (c.a.4 + c.b.4);
        // (m_b / rho_bar) (u_b - u_a) W_ab
        let s = c.m_b / rho_bar * w_spec(r, c.h);
        let (ex, ey) = (-s * ux, -s * uy);
        let (vx, vy) = Xsph.value(&k, &c.pair());
        let got = on_a((vx.0, vy.0));
        let scale = s * ux.hypot(uy);
        close(got.0, ex, scale, &format!("case {i}, x"));
        close(got.1, ey, scale, &format!("case {i}, y"));
        // u_b - u_a has the sign of -u_ab.
        assert!(got.0 * ux + got.1 * uy < 0.0, "case {i}: XSPH sign");
    }
    assert_eq!(<Xsph as XsphTerm<f64>>::NAME, "xsph");
}

#[test]
fn the_off_terms_add_nothing() {
    let c = CASES[0];
    let k = c.kernel();
    let got = added(START, |acc| NoViscosity.add(&c.pair(), acc));
    assert_eq!(got, (0.0, 0.0));
    let (vx, vy) = NoXsph.value(&k, &c.pair());
    assert_eq!((vx.0, vy.0), (0.0, 0.0));
    const { assert!(!<NoXsph as XsphTerm<f64>>::ON && <Xsph as XsphTerm<f64>>::ON) };
    assert_eq!(<NoViscosity as ViscosityTerm<f64>>::NAME, "none");
    assert_eq!(<NoXsph as XsphTerm<f64>>::NAME, "off");
}

#[test]
fn the_pair_terms_conserve_momentum_and_mass_between_a_and_b() {
    // Swapping a and b (equal masses) reverses the pressure and viscous forces and leaves the
    // continuity rate: the symmetric forms of SPEC 1.2-1.3.
    let nu = 1.0e-6;
    for (i, c) in CASES.iter().enumerate() {
        let swapped = Case {
            a: c.b,
            b: c.a,
            ..*c
        };
        let terms = |c: &Case| {
            let (own, pr) = (c.own(), c.pair());
            let mut acc = pressure(&own, &pr);
            MorrisViscosity { nu }.add(&pr, &mut acc);
            ArtificialViscosity {
                alpha_c_h: 0.01 * 17.0 * c.h,
            }
            .add(&pr, &mut acc);
            (continuity(&pr).0, (acc.0 .0, acc.1 .0))
        };
        let ((d_ab, f_ab), (d_ba, f_ba)) = (terms(c), terms(&swapped));
        let scale = f_ab.0.hypot(f_ab.1);
        close(
            d_ba,
            d_ab,
            d_ab.abs(),
            &format!("case {i}: continuity symmetric"),
        );
        close(
            f_ba.0,
            -f_ab.0,
            scale,
            &format!("case {i}: force x antisymmetric"),
        );
        close(
            f_ba.1,
            -f_ab.1,
            scale,
            &format!("case {i}: force y antisymmetric"),
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Density diffusion (delta-SPH), from Molteni & Colagrossi (2009) and Fourtakas et al. (2019).
// ---------------------------------------------------------------------------------------------

/// `delta h c_s psi_ab . grad_a W_ab V_b`, `psi_ab = 2 (rho_b - rho_a - rho_h) (r_b - r_a) /
/// (|r_ab|^2 + eta^2)`, written out with the spec's gradient.
fn diffusion_spec(c: &Case, delta: f64, c_s: f64, rho_h: f64) -> f64 {
    let ((rx, ry), _, r) = c.geometry();
    let (gx, gy) = c.grad_w();
    let (ra, rb) = (c.a.4, c.b.4);
    let eta2 = 0.01 * c.h * c.h;
    let psi = 2.0 * (rb - ra - rho_h) / (r * r + eta2);
    delta * c.h * c_s * psi * (-rx * gx - ry * gy) * c.m_b / rb
}

/// What `term` adds to a non-zero start (a term must add, not overwrite).
fn diffusion_added(term: impl DiffusionTerm<f64>, a: &Own<One<f64>>, pr: &Pair<One<f64>>) -> f64 {
    share(term, a, pr, false)
}

/// What `term` adds to b's rate from a's side of the pair.
fn diffusion_back(term: impl DiffusionTerm<f64>, a: &Own<One<f64>>, pr: &Pair<One<f64>>) -> f64 {
    share(term, a, pr, true)
}

fn share(term: impl DiffusionTerm<f64>, a: &Own<One<f64>>, pr: &Pair<One<f64>>, back: bool) -> f64 {
    let start = One(0.37);
    let mut d = start;
    if back {
        term.add_back(a, pr, &mut d);
    } else {
        term.add(a, pr, &mut d);
    }
    d.0 - start.0
}

/// b's share of `term` from a's side equals a's share of the pair seen from b.
fn back_is_swapped(term: impl DiffusionTerm<f64>, c: &Case, what: &str) {
    let swapped = Case {
        a: c.b,
        b: c.a,
        ..*c
    };
    let want = diffusion_added(term, &swapped.own(), &swapped.pair());
    close(
        diffusion_back(term, &c.own(), &c.pair()),
        want,
        1e-300,
        what,
    );
}

#[test]
fn b_s_share_of_the_diffusion_is_a_s_share_of_the_swapped_pair() {
    let (delta, c_s, rho0, g) = (0.1, 17.2, 1000.0, 9.81);
    for (i, c) in CASES.iter().enumerate() {
        let coef = 2.0 * delta * c.h * c_s;
        back_is_swapped(MolteniDiffusion { coef }, c, &format!("Molteni, case {i}"));
        let f = fourtakas(coef, c_s, rho0, g);
        back_is_swapped(f, c, &format!("Fourtakas, case {i}"));
        assert_eq!(diffusion_back(NoDiffusion, &c.own(), &c.pair()), 0.0);
    }
}

fn fourtakas(coef: f64, c_s: f64, rho0: f64, g: f64) -> FourtakasDiffusion<f64> {
    let b = c_s * c_s * rho0 / GAMMA as f64;
    FourtakasDiffusion {
        coef,
        x_per_m: rho0 * g / b,
        k1: rho0 / 7.0,
        k2: 3.0 * rho0 / 49.0,
    }
}

#[test]
fn density_diffusion_molteni_and_fourtakas_follow_their_formulas() {
    let (delta, c_s, rho0, g) = (0.1, 17.2, 1000.0, 9.81);
    let b = c_s * c_s * rho0 / GAMMA as f64;
    for (i, c) in CASES.iter().enumerate() {
        let coef = 2.0 * delta * c.h * c_s;
        let (a, pr) = (c.own(), c.pair());
        let got = diffusion_added(MolteniDiffusion { coef }, &a, &pr);
        let want = diffusion_spec(c, delta, c_s, 0.0);
        close(got, want, 1e-300, &format!("Molteni, case {i}"));
        // A denser neighbour raises rho_a.
        assert_eq!(got > 0.0, c.b.4 > c.a.4, "Molteni diffuses, case {i}");
        let got = diffusion_added(fourtakas(coef, c_s, rho0, g), &a, &pr);
        let y_ab = c.a.1 - c.b.1;
        let rho_h = rho0 * ((1.0 + rho0 * g * y_ab / b).powf(1.0 / 7.0) - 1.0);
        let want = diffusion_spec(c, delta, c_s, rho_h);
        // The hydrostatic part to second order in x = rho0 g y_ab / B (x < 0.003 here): the
        // third-order term is 13 x^2 / 49 of the first, below 1e-5 of the hydrostatic part.
        let scale = (want - diffusion_spec(c, delta, c_s, 0.0)).abs() * 1e-5;
        assert!(
            (got - want).abs() <= scale.max(1e-12 * want.abs()),
            "Fourtakas, case {i}: {got:e} vs {want:e}"
        );
        assert_eq!(diffusion_added(NoDiffusion, &a, &pr), 0.0);
    }
}

#[test]
fn fourtakas_diffusion_leaves_a_hydrostatic_pair_alone() {
    // a above b, both at their hydrostatic densities: no flux, where Molteni's term has one.
    let (c_s, rho0, g, h) = (17.2, 1000.0, 9.81, 0.015);
    let (ya, yb) = (0.29, 0.278);
    let rho = |y: f64| Tait::<f64>::hydrostatic_density(rho0, c_s, g, 0.3 - y);
    let c = Case {
        h,
        m_b: 0.1,
        a: (0.004, ya, 0.0, 0.0, rho(ya), 0.0),
        b: (0.0, yb, 0.0, 0.0, rho(yb), 0.0),
    };
    let (a, pr) = (c.own(), c.pair());
    let coef = 2.0 * 0.1 * h * c_s;
    let d_m = diffusion_added(MolteniDiffusion { coef }, &a, &pr);
    let d_f = diffusion_added(fourtakas(coef, c_s, rho0, g), &a, &pr);
    assert!(
        d_m > 0.0,
        "Molteni diffuses the hydrostatic gradient: {d_m}"
    );
    // Fourtakas's rho^H_ab is the hydrostatic density at depth y_ab below a free surface, not
    // the difference between a's and b's at their depths: the two differ by the profile's
    // curvature, 2e-3 of the difference here.
    assert!(
        d_f.abs() < 5e-3 * d_m,
        "Fourtakas: {d_f} against Molteni's {d_m}"
    );
}
