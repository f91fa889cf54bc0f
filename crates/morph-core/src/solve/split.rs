//! The split ("twisted") Cholesky factorisation of the space-time Hessian, for two threads.
//!
//! The unknowns form one chain of frames, each coupled only to its neighbours (block
//! tridiagonal in time). Cut at the middle frame s: with E the frames before it and F
//! those after,
//!
//!   H = [H_EE 0 C_E; 0 H_FF C_F; C_Eᵀ C_Fᵀ S],
//!
//! and the two augmented halves Hₕ = [H_hh C_h; C_hᵀ S] (h = E, F) are principal
//! submatrices of H that share nothing but S. Each is factored on its own thread by faer
//! (its own order, frame s last): Lₕ = [L_hh 0; L_sh Rₕ] with Rₕ Rₕᵀ = S − L_sh L_shᵀ. H's
//! factor in the order (E, F, s) is then [L_EE 0 0; 0 L_FF 0; L_sE L_sF R] with
//!
//!   R Rᵀ = S − L_sE L_sEᵀ − L_sF L_sFᵀ = R_E R_Eᵀ + R_F R_Fᵀ − S,
//!
//! one dense Cholesky of frame s's size. H is positive definite exactly when both halves
//! and R Rᵀ are. A solve L Lᵀ x = b runs each half's triangular solves on its thread:
//! forward with Hₕ's factor on (b_h, 0) gives y_h and −Rₕ⁻¹ L_sh y_h, so frame s's forward
//! value is R⁻¹(b_s + R_E ŷ_E + R_F ŷ_F) (ŷₕ the halves' frame-s results); backward with
//! Hₕ's factor on (y_h, Rₕᵀ x_s) gives x_h. The halves cost what the whole factor's two
//! branches below frame s cost in one pass, so the factorisations and the solves take
//! about half the time on two cores.

use super::ordering::{cholesky_flops, factorize, SpaceTime};
use crate::energy::HessianPattern;
use crate::parallel::both;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::{cholesky_in_place, cholesky_in_place_scratch, LltRegularization};
use faer::linalg::matmul::triangular::{matmul, BlockStructure};
use faer::linalg::triangular_solve::{solve_lower_triangular_in_place, solve_upper_triangular_in_place};
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::supernodal::SupernodalLltRef;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::SymbolicSparseColMatRef;
use faer::{Accum, Conj, Mat, MatMut, MatRef, Par, Side};

/// A precision the split factor works in (the Newton factor's double, or single as a
/// preconditioner).
pub trait Real: faer::traits::RealField + Copy + Send + Sync {
    fn of(v: f64) -> Self;
    fn to(self) -> f64;
}

impl Real for f64 {
    fn of(v: f64) -> f64 {
        v
    }
    fn to(self) -> f64 {
        self
    }
}

impl Real for f32 {
    fn of(v: f64) -> f32 {
        v as f32
    }
    fn to(self) -> f64 {
        self as f64
    }
}

/// One augmented half Hₕ: its pattern, where its values come from in H's, and its analysis.
struct Half {
    n: usize,
    /// Frame s's coordinates.
    pf: usize,
    col_ptr: Vec<u32>,
    row_idx: Vec<u32>,
    /// Index in H's lower-triangle values of each local entry.
    take: Vec<u32>,
    symbolic: SymbolicCholesky<u32>,
    /// Where the positions before frame s's are in the half's own part of H's unknowns.
    own: Vec<u32>,
    mem: MemBuffer,
}

/// One half's numeric values in one precision.
struct HalfValues<T> {
    a: Vec<T>,
    l: Vec<T>,
    /// The right-hand side in factor positions, kept from the forward to the backward solve.
    z: Vec<T>,
    /// Rₕ (frame s's trailing block of Lₕ, lower).
    r: Mat<T>,
}

/// The numeric factor in one precision.
struct Values<T> {
    halves: [HalfValues<T>; 2],
    /// R, the factor of frame s's Schur complement (lower).
    r: Mat<T>,
    /// Frame s's part of a right-hand side.
    s: Mat<T>,
}

/// The split factor of one Hessian pattern (see the module).
pub struct Split {
    per_frame: usize,
    /// First unknown of frame s.
    sep: usize,
    halves: [Half; 2],
    /// (row, column, index in H's values) of frame s's lower-triangle block, rows and
    /// columns relative to frame s.
    sep_entries: Vec<(u32, u32, u32)>,
    dense_mem: MemBuffer,
    double: Option<Values<f64>>,
    single: Option<Values<f32>>,
}

/// The lower-triangle pattern of H restricted to unknowns `lo..hi`, renumbered from 0,
/// with each entry's index in H's values.
fn restrict(col_ptr: &[u32], row_idx: &[u32], lo: usize, hi: usize) -> (Vec<u32>, Vec<u32>, Vec<u32>) {
    let (mut cp, mut ri, mut take) = (vec![0u32], Vec::new(), Vec::new());
    for c in lo..hi {
        let (a, b) = (col_ptr[c] as usize, col_ptr[c + 1] as usize);
        for (k, &r) in (a..b).zip(&row_idx[a..b]) {
            if (r as usize) < hi {
                ri.push(r - lo as u32);
                take.push(k as u32);
            }
        }
        cp.push(ri.len() as u32);
    }
    (cp, ri, take)
}

impl Half {
    /// The half of unknowns `base..base + n` in the order `order` (H's unknowns, frame s's
    /// last, from H's unknown `sep`); `own_base`: H's first unknown of the half's own part.
    /// `None` if faer's analysis does not keep frame s last.
    fn new(
        pattern: &HessianPattern,
        base: usize,
        n: usize,
        own_base: usize,
        order: &[u32],
        sep: usize,
        pf: usize,
    ) -> Option<Half> {
        let (col_ptr, row_idx, take) = restrict(&pattern.col_ptr, &pattern.row_idx, base, base + n);
        let fwd: Vec<u32> = order.iter().map(|&i| i - base as u32).collect();
        let mut inv = vec![u32::MAX; n];
        for (k, &i) in fwd.iter().enumerate() {
            *inv.get_mut(i as usize)? = k as u32;
        }
        if fwd.len() != n || inv.contains(&u32::MAX) {
            return None;
        }
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
            ..Default::default()
        };
        let perm = PermRef::new_checked(&fwd, &inv, n);
        let symbolic = factorize_symbolic_cholesky(sym, Side::Lower, SymmetricOrdering::Custom(perm), params).ok()?;
        // faer may reorder within its elimination tree: the solves below need its order,
        // with frame s's coordinates at the end in their natural order.
        let fwd: Vec<u32> = symbolic.perm()?.arrays().0.to_vec();
        if fwd[n - pf..].iter().enumerate().any(|(j, &i)| i as usize + base != sep + j) {
            return None;
        }
        let own = fwd[..n - pf].iter().map(|&i| (i as usize + base - own_base) as u32).collect();
        let req = StackReq::any_of(&[
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
            symbolic.factorize_numeric_llt_scratch::<f32>(Par::Seq, Default::default()),
            supernodal_solve_scratch(&symbolic)?,
        ]);
        let mem = MemBuffer::try_new(req).ok()?;
        Some(Half { n, pf, col_ptr, row_idx, take, symbolic, own, mem })
    }

    fn values<T: Real>(&self) -> HalfValues<T> {
        let pf = self.pf;
        HalfValues {
            a: vec![T::of(0.0); self.take.len()],
            l: vec![T::of(0.0); self.symbolic.len_val()],
            z: vec![T::of(0.0); self.n],
            r: Mat::zeros(pf, pf),
        }
    }

    /// Factor Hₕ + shift·I (H's lower-triangle `values`) and read Rₕ off the factor; false
    /// if not positive definite.
    fn factor<T: Real>(&mut self, v: &mut HalfValues<T>, values: &[f64], shift: f64) -> bool {
        let pf = self.pf;
        for (a, &k) in v.a.iter_mut().zip(&self.take) {
            *a = T::of(values[k as usize]);
        }
        if shift > 0.0 {
            for &d in &self.col_ptr[..self.n] {
                let d = d as usize;
                v.a[d] = T::of(values[self.take[d] as usize] + shift);
            }
        }
        let sym = SymbolicSparseColMatRef::new_checked(self.n, self.n, &self.col_ptr, None, &self.row_idx);
        let ok = factorize(&self.symbolic, sym, &v.a, &mut v.l, &mut self.mem);
        if ok {
            let SymbolicCholeskyRaw::Supernodal(sn) = self.symbolic.raw() else { return false };
            let llt = SupernodalLltRef::new(sn, &v.l);
            let off = self.n - pf;
            v.r.fill(T::of(0.0));
            for s in (0..sn.n_supernodes()).rev() {
                let node = llt.supernode(s);
                let (start, val) = (node.start(), node.val());
                let width = val.ncols();
                if start + width <= off {
                    break;
                }
                for j in (off.max(start) - start)..width {
                    let c = start + j - off;
                    for i in j..width {
                        v.r[(start + i - off, c)] = val[(i, j)];
                    }
                    for (k, &row) in node.pattern().iter().enumerate() {
                        v.r[(row as usize - off, c)] = val[(width + k, j)];
                    }
                }
            }
        }
        ok
    }

    /// Forward: z = Lₕ⁻¹ (b_h, 0) from the half's own part `own` of b.
    fn forward<T: Real>(&mut self, v: &mut HalfValues<T>, own: &[f64]) {
        let off = self.n - self.pf;
        for (z, &i) in v.z[..off].iter_mut().zip(&self.own) {
            *z = T::of(own[i as usize]);
        }
        v.z[off..].fill(T::of(0.0));
        let SymbolicCholeskyRaw::Supernodal(sn) = self.symbolic.raw() else { unreachable!("forced supernodal") };
        SupernodalLltRef::new(sn, &v.l).l_solve_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(&mut v.z, self.n, 1),
            Par::Seq,
            MemStack::new(&mut self.mem),
        );
    }

    /// Backward: x_h from z's forward values and frame s's x_s (in `xs`), into `own`.
    fn backward<T: Real>(&mut self, v: &mut HalfValues<T>, xs: MatRef<'_, T>, own: &mut [f64]) {
        let (pf, n) = (self.pf, self.n);
        let off = n - pf;
        matmul(
            MatMut::from_column_major_slice_mut(&mut v.z[off..], pf, 1),
            BlockStructure::Rectangular,
            Accum::Replace,
            v.r.transpose(),
            BlockStructure::TriangularUpper,
            xs,
            BlockStructure::Rectangular,
            T::of(1.0),
            Par::Seq,
        );
        let SymbolicCholeskyRaw::Supernodal(sn) = self.symbolic.raw() else { unreachable!("forced supernodal") };
        SupernodalLltRef::new(sn, &v.l).l_transpose_solve_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(&mut v.z, n, 1),
            Par::Seq,
            MemStack::new(&mut self.mem),
        );
        for (&z, &i) in v.z[..off].iter().zip(&self.own) {
            own[i as usize] = z.to();
        }
    }
}

/// Scratch of the supernodal triangular solves with one right-hand side.
fn supernodal_solve_scratch(symbolic: &SymbolicCholesky<u32>) -> Option<StackReq> {
    match symbolic.raw() {
        SymbolicCholeskyRaw::Supernodal(sn) => Some(StackReq::or(
            sn.solve_in_place_scratch::<f64>(1, Par::Seq),
            sn.solve_in_place_scratch::<f32>(1, Par::Seq),
        )),
        SymbolicCholeskyRaw::Simplicial(_) => None,
    }
}

impl Split {
    /// The split factor of `pattern` (unknown `t·per_frame + r` is coordinate r of free
    /// frame t), its halves in the space-time `dissection` or time-major order, with the
    /// multiply-adds of its larger half's factorisation; `None` if the pattern is not one
    /// chain of at least three frames or an analysis fails.
    pub fn new(pattern: &HessianPattern, per_frame: usize, dissection: bool) -> Option<(Split, f64)> {
        let pf = per_frame;
        let st = SpaceTime::from_pattern(pattern.n, pf, &pattern.col_ptr, &pattern.row_idx)?;
        let (m, [early, late]) = st.split_orders(dissection)?;
        let sep = m * pf;
        let (a, b) = both(
            || Half::new(pattern, 0, sep + pf, 0, &early, sep, pf),
            || Half::new(pattern, sep, pattern.n - sep, sep + pf, &late, sep, pf),
        );
        let (a, b) = (a?, b?);
        let flops = cholesky_flops(&a.symbolic).max(cholesky_flops(&b.symbolic));
        let mut sep_entries = Vec::new();
        for c in sep..sep + pf {
            for k in pattern.col_ptr[c] as usize..pattern.col_ptr[c + 1] as usize {
                let r = pattern.row_idx[k] as usize;
                if r < sep + pf {
                    sep_entries.push(((r - sep) as u32, (c - sep) as u32, k as u32));
                }
            }
        }
        let dense_mem = MemBuffer::try_new(StackReq::or(
            cholesky_in_place_scratch::<f64>(pf, Par::Seq, Default::default()),
            cholesky_in_place_scratch::<f32>(pf, Par::Seq, Default::default()),
        ))
        .ok()?;
        let split = Split { per_frame: pf, sep, halves: [a, b], sep_entries, dense_mem, double: None, single: None };
        Some((split, flops))
    }

    /// Factor H + shift·I in double (`single` false) or single precision; false if it is
    /// not positive definite.
    pub fn factor(&mut self, values: &[f64], shift: f64, single: bool) -> bool {
        if single {
            let mut v = self.single.take().unwrap_or_else(|| self.values());
            let ok = self.factor_in(&mut v, values, shift);
            self.single = Some(v);
            ok
        } else {
            let mut v = self.double.take().unwrap_or_else(|| self.values());
            let ok = self.factor_in(&mut v, values, shift);
            self.double = Some(v);
            ok
        }
    }

    /// Solve with the last factorisation in `single` or double precision, in place.
    pub fn apply(&mut self, rhs: &mut [f64], single: bool) {
        if single {
            let mut v = self.single.take().expect("a single-precision factorisation");
            self.apply_in(&mut v, rhs);
            self.single = Some(v);
        } else {
            let mut v = self.double.take().expect("a double-precision factorisation");
            self.apply_in(&mut v, rhs);
            self.double = Some(v);
        }
    }

    fn values<T: Real>(&self) -> Values<T> {
        Values {
            halves: [self.halves[0].values(), self.halves[1].values()],
            r: Mat::zeros(self.per_frame, self.per_frame),
            s: Mat::zeros(self.per_frame, 1),
        }
    }

    fn factor_in<T: Real>(&mut self, v: &mut Values<T>, values: &[f64], shift: f64) -> bool {
        let [ha, hb] = &mut self.halves;
        let [va, vb] = &mut v.halves;
        let (ok_a, ok_b) = both(|| ha.factor(va, values, shift), || hb.factor(vb, values, shift));
        if !(ok_a && ok_b) {
            return false;
        }
        // R Rᵀ = R_E R_Eᵀ + R_F R_Fᵀ − S (lower triangles).
        v.r.fill(T::of(0.0));
        for &(r, c, k) in &self.sep_entries {
            let d = if r == c { shift } else { 0.0 };
            v.r[(r as usize, c as usize)] = T::of(-(values[k as usize] + d));
        }
        for h in [&va.r, &vb.r] {
            matmul(
                v.r.as_mut(),
                BlockStructure::TriangularLower,
                Accum::Add,
                h.as_ref(),
                BlockStructure::TriangularLower,
                h.transpose(),
                BlockStructure::TriangularUpper,
                T::of(1.0),
                Par::Seq,
            );
        }
        cholesky_in_place(
            v.r.as_mut(),
            LltRegularization::default(),
            Par::Seq,
            MemStack::new(&mut self.dense_mem),
            Default::default(),
        )
        .is_ok()
    }

    fn apply_in<T: Real>(&mut self, v: &mut Values<T>, rhs: &mut [f64]) {
        let (sep, pf) = (self.sep, self.per_frame);
        for (s, &b) in v.s.col_mut(0).iter_mut().zip(&rhs[sep..sep + pf]) {
            *s = T::of(b);
        }
        let (own_a, rest) = rhs.split_at_mut(sep);
        let (xs_out, own_b) = rest.split_at_mut(pf);
        let [ha, hb] = &mut self.halves;
        let [va, vb] = &mut v.halves;
        both(|| ha.forward(va, own_a), || hb.forward(vb, own_b));
        // b_s + R_E ŷ_E + R_F ŷ_F, then R⁻ᵀ R⁻¹ of it.
        for hv in [&*va, &*vb] {
            let off = hv.z.len() - pf;
            matmul(
                v.s.as_mut(),
                BlockStructure::Rectangular,
                Accum::Add,
                hv.r.as_ref(),
                BlockStructure::TriangularLower,
                MatRef::from_column_major_slice(&hv.z[off..], pf, 1),
                BlockStructure::Rectangular,
                T::of(1.0),
                Par::Seq,
            );
        }
        solve_lower_triangular_in_place(v.r.as_ref(), v.s.as_mut(), Par::Seq);
        solve_upper_triangular_in_place(v.r.transpose(), v.s.as_mut(), Par::Seq);
        let xs = v.s.as_ref();
        both(|| ha.backward(va, xs, own_a), || hb.backward(vb, xs, own_b));
        for (o, s) in xs_out.iter_mut().zip(xs.col(0).iter()) {
            *o = s.to();
        }
    }
}
