/* ----------------------------------------------------------------------
   erosim - solid particle erosion with LAMMPS
   pair_style sph/solid

   Each step runs two neighbour passes:
     A  velocity gradient: A_i = sum_j m_j (x_j - x_i) (x) g_ij and B_i = sum_j m_j (v_j - v_i) (x) g_ij
        with g_ij = grad_i W(|x_i - x_j|); with the Randles-Libersky correction L_i = B_i A_i^-1
        (exact for linear velocity fields), without it L_i = B_i / rho_i;
     -  material update of every owned particle (continuity, EOS, Jaumann stress with radial
        return, heating, damage, energy) from L_i;
     B  forces F_ij = m_i m_j (P_i + P_j) g_ij with P_i = sigma_i A_i^-1 / rho_i (corrected) or
        sigma_i / rho_i^2, plus Monaghan viscosity and Gray-Monaghan-Swift artificial stress.
   Using the same corrected gradient in L_i and P_i makes the stress power in the energy equation
   exactly the work of the SPH forces, so the semi-discrete total energy is conserved; pair
   forces are equal and opposite, so linear momentum is conserved to round-off.
------------------------------------------------------------------------- */

#include "pair_sph_solid.h"

#include "sph_solid_fault.h"

#include "guards/tensile_clump.h"
#include "material/power.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "update.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using erosim::Material;
using erosim::Mat3;
using erosim::PointState;
using erosim::PointStatus;
using erosim::Sym3;

const char *const PairSPHSolid::state_names[PairSPHSolid::NSTATE] = {
    "sph_rho", "sph_e", "sph_p", "sph_ep", "sph_epdot", "sph_T",
    "sph_D",   "sph_wp", "sph_eav", "sph_eas", "sph_seq", "sph_cost"};

static constexpr int NGRAD = 15;    // A (6) + B (9)
static constexpr int NFWD = 19;     // P (9) + rho + c + viscosity switch + can-clump flag + R (6)
static constexpr int NFWD_NO_AS = 13;
static constexpr int FWD_CLUMP = 12;
static constexpr int FWD_R = 13;
static constexpr int NACC2 = 5;     // de_av, de_as, xsph (3)
enum { COMM_GRAD = 0, COMM_FWD = 1, COMM_ACC2 = 2 };
enum { FAULT_UNSUPPORTED = 0x100, FAULT_FAILED = 0x200 };    // or-ed into a material fault code

/* ---------------------------------------------------------------------- */

PairSPHSolid::PairSPHSolid(LAMMPS *lmp) :
    Pair(lmp), h(0.0), kernel_kind(erosim::KernelKind::WendlandC2), correction_flag(1),
    av_alpha(1.0), av_beta(2.0), av_switch(SWITCH_VOLUMETRIC), as_flag(0), as_eps(0.3), as_n(4.0), as_spacing(0.0), clump_flag(0), clump_fraction(0.3), clump_spacing(0.0), clump_rsq(0.0), xsph_flag(0),
    xsph_eps(0.0), cut_global(0.0), varh_flag(0), w_spacing(1.0), nmax(0), grad(nullptr), fwd(nullptr),
    acc2(nullptr), mass(nullptr), csound(nullptr), xsph_dv(nullptr), npair_max(0), pair_j(nullptr),
    pair_fac(nullptr), pair_w(nullptr), npair_w_max(0), pair_end(nullptr), inum_max(0), comm_stage(COMM_GRAD),
    compute_seconds(0.0), stress_index(-1), state_index_ok(0)
{
  restartinfo = 1;
  single_enable = 0;
  one_coeff = 0;
  manybody_flag = 0;
  comm_forward = NFWD;
  comm_reverse = NGRAD;
  for (int &k : state_index) k = -1;
}

/* ---------------------------------------------------------------------- */

PairSPHSolid::~PairSPHSolid()
{
  if (copymode) return;
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
  }
  memory->destroy(grad);
  memory->destroy(fwd);
  memory->destroy(acc2);
  memory->destroy(mass);
  memory->destroy(csound);
  memory->destroy(xsph_dv);
  memory->destroy(pair_j);
  memory->destroy(pair_fac);
  memory->destroy(pair_w);
  memory->destroy(pair_end);
}

/* ----------------------------------------------------------------------
   one step: gradient pass, material update, force pass
------------------------------------------------------------------------- */

void PairSPHSolid::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  if (!state_index_ok) find_state_vectors();
  grow_scratch();

  double **x = atom->x;
  int *type = atom->type;
  tagint *tag = atom->tag;
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  const int newton = force->newton_pair;
  const int dim = domain->dimension;
  const double dt = update->setupflag ? 0.0 : update->dt;
  const double cut2 = cut_global * cut_global;

  for (int i = 0; i < nall; i++) mass[i] = atom->rmass ? atom->rmass[i] : atom->mass[type[i]];
  const int nclear = newton ? nall : nlocal;
  memset(&grad[0][0], 0, sizeof(double) * nclear * NGRAD);
  memset(&acc2[0][0], 0, sizeof(double) * nclear * NACC2);

  double busy = 0.0;
  double t_start = MPI_Wtime();
  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;

  int nlisted = 0;
  for (int ii = 0; ii < inum; ii++) nlisted += numneigh[ilist[ii]];
  grow_pairs(inum, nlisted, as_flag || xsph_flag);

  // ---- pass A: velocity gradient sums
  if (dim == 2) varh_flag ? gradient_pass<2, true>(cut2, newton, nlocal) : gradient_pass<2, false>(cut2, newton, nlocal);
  else varh_flag ? gradient_pass<3, true>(cut2, newton, nlocal) : gradient_pass<3, false>(cut2, newton, nlocal);
  busy += MPI_Wtime() - t_start;
  if (newton) {
    comm_stage = COMM_GRAD;
    comm->reverse_comm(this, NGRAD);
  }
  t_start = MPI_Wtime();

  // ---- material update of owned particles
  double *rho = atom->dvector[state_index[RHO]];
  double *e = atom->dvector[state_index[ENERGY]];
  double *pres = atom->dvector[state_index[PRESSURE]];
  double *ep = atom->dvector[state_index[EP]];
  double *epdot = atom->dvector[state_index[EPDOT]];
  double *temp = atom->dvector[state_index[TEMP]];
  double *dmg = atom->dvector[state_index[DAMAGE]];
  double *wp = atom->dvector[state_index[WP]];
  double *eav = atom->dvector[state_index[EAV]];
  double *eas = atom->dvector[state_index[EAS]];
  double *seq = atom->dvector[state_index[SEQ]];
  double **sdev = atom->darray[stress_index];

  erosim::ParticleFault fault;
  // the correction needs a well-conditioned A: det(A) against (tr A / 3)^3 detects neighbour sets
  // that are (nearly) collinear or coplanar; particles at edges and corners of a body have a
  // small but well-conditioned A and keep the correction (and with it exact angular momentum)
  const double conditioning_floor = 1.0e-3;
  for (int i = 0; i < nlocal; i++) {
    const Material &mat = materials[type[i]];
    if (rho[i] == 0.0) rho[i] = mat.rho0;
    if (temp[i] == 0.0) temp[i] = mat.strength.T_ref;
    const double *gi = grad[i];

    Sym3 a = {gi[0], gi[1], gi[2], gi[3], gi[4], gi[5]};
    Sym3 ainv;
    bool corrected = false;
    if (correction_flag) {
      if (dim == 2) a.zz = 0.5 * (a.xx + a.yy);    // inert third axis at the in-plane scale
      const double det = erosim::invert_sym(a, ainv);
      const double t3 = (a.xx + a.yy + a.zz) / 3.0;
      corrected = t3 > 1.0e-3 * rho[i] && det > conditioning_floor * t3 * t3 * t3;
    }
    if (!corrected) {
      const double ir = 1.0 / rho[i];
      ainv = {ir, ir, ir, 0.0, 0.0, 0.0};
    }
    // L = B A^-1 (A^-1 symmetric)
    Mat3 l;
    for (int r = 0; r < 3; r++) {
      const double b0 = gi[6 + 3 * r], b1 = gi[7 + 3 * r], b2 = gi[8 + 3 * r];
      l.m[r][0] = b0 * ainv.xx + b1 * ainv.xy + b2 * ainv.xz;
      l.m[r][1] = b0 * ainv.xy + b1 * ainv.yy + b2 * ainv.yz;
      l.m[r][2] = b0 * ainv.xz + b1 * ainv.yz + b2 * ainv.zz;
    }
    if (dim == 2) l.m[0][2] = l.m[1][2] = l.m[2][0] = l.m[2][1] = l.m[2][2] = 0.0;

    PointState st;
    st.rho = rho[i];
    st.e = e[i];
    st.p = pres[i];
    st.ep = ep[i];
    st.epdot = epdot[i];
    st.T = temp[i];
    st.D = dmg[i];
    st.wp = wp[i];
    st.s = {sdev[i][0], sdev[i][1], sdev[i][2], sdev[i][3], sdev[i][4], sdev[i][5]};

    PointStatus status = PointStatus::Ok;
    if (dt > 0.0) {
      status = erosim::update_material_point(mat, l, dt, st);
    } else {
      // set-up pass: forces from the current state, nothing advanced; the pressure is a state
      // variable (kept exact across restarts) and is only derived here for fresh particles
      if (st.p == 0.0) {
        st.p = erosim::eos_pressure(mat.eos, mat.rho0, st.rho, st.e);
        if (st.D >= 1.0 && st.p < 0.0) st.p = 0.0;
      }
    }
    if (status != PointStatus::Ok) {
      // flags for the hint: a particle without the kernel correction (too few neighbours: a
      // fragment or a free edge) and a failed one; a density that underflowed is reported by
      // its value before the step, which shows how far it had already expanded
      const int flags = (corrected ? 0 : FAULT_UNSUPPORTED) | (st.D >= 1.0 ? FAULT_FAILED : 0);
      const double ratio = (status == PointStatus::NonPositiveDensity ? rho[i] : st.rho) / mat.rho0;
      fault.record(tag[i], static_cast<int>(status) | flags, ratio, x[i]);
      continue;
    }
    rho[i] = st.rho;
    e[i] = st.e;
    pres[i] = st.p;
    ep[i] = st.ep;
    epdot[i] = st.epdot;
    temp[i] = st.T;
    dmg[i] = st.D;
    wp[i] = st.wp;
    seq[i] = erosim::von_mises(st.s);
    sdev[i][0] = st.s.xx; sdev[i][1] = st.s.yy; sdev[i][2] = st.s.zz;
    sdev[i][3] = st.s.xy; sdev[i][4] = st.s.xz; sdev[i][5] = st.s.yz;

    const Sym3 sig = erosim::cauchy_stress(st);
    const double ir = 1.0 / st.rho;
    const Mat3 sm = erosim::to_mat(sig);
    const Mat3 am = erosim::to_mat(ainv);
    const Mat3 pm = erosim::matmul(sm, am);
    double *fw = fwd[i];
    for (int r = 0; r < 3; r++)
      for (int c = 0; c < 3; c++) fw[3 * r + c] = pm.m[r][c] * ir;
    fw[9] = st.rho;
    fw[10] = csound[i] = erosim::sound_speed(mat, st);
    fw[FWD_CLUMP] = erosim::can_clump(st.p, st.D) ? 1.0 : 0.0;
    // viscosity switch: full viscosity where the flow compresses, little where it only shears
    //   balsara:    |div v| / (|div v| + |curl v| + eps c/h)          (Balsara 1995)
    //   volumetric: |div v| / (|div v| + epsdot_dev + eps c/h), epsdot_dev = sqrt(2/3 D':D');
    //               unlike Balsara it also vanishes in irrotational isochoric flow (pure shear,
    //               the radial outflow under a punch), which is most of the plastic flow
    if (av_switch == SWITCH_NONE) {
      fw[11] = 1.0;
    } else {
      const double div = l.m[0][0] + l.m[1][1] + l.m[2][2];
      double other;
      if (av_switch == SWITCH_BALSARA) {
        const double wx = l.m[2][1] - l.m[1][2], wy = l.m[0][2] - l.m[2][0], wz = l.m[1][0] - l.m[0][1];
        other = sqrt(wx * wx + wy * wy + wz * wz);
      } else {
        const Sym3 dd = erosim::deviator(erosim::symmetric_part(l));
        other = sqrt(2.0 / 3.0 * erosim::ddot(dd, dd));
      }
      fw[11] = std::fabs(div) / (std::fabs(div) + other + 1.0e-4 * fw[10] / smoothing_length(type[i]));
    }
    if (as_flag) {
      double ev[3];
      Mat3 vec;
      erosim::eigen_sym(sig, ev, vec);
      double rp[3];
      for (int k = 0; k < 3; k++) rp[k] = (ev[k] > 0.0) ? -as_eps * ev[k] * ir * ir : 0.0;
      auto comp = [&](int a1, int b1) {
        return vec.m[a1][0] * rp[0] * vec.m[b1][0] + vec.m[a1][1] * rp[1] * vec.m[b1][1] +
            vec.m[a1][2] * rp[2] * vec.m[b1][2];
      };
      double *r6 = fw + FWD_R;
      r6[0] = comp(0, 0); r6[1] = comp(1, 1); r6[2] = comp(2, 2);
      r6[3] = comp(0, 1); r6[4] = comp(0, 2); r6[5] = comp(1, 2);
    }
  }

  busy += MPI_Wtime() - t_start;
  erosim::ParticleFault first;
  if (erosim::gather_fault(world, fault, first)) {
    const auto status = static_cast<PointStatus>(first.code & ~(FAULT_UNSUPPORTED | FAULT_FAILED));
    std::string hint = "reduce the time step (fix sph/solid/integrate cfl) or raise the artificial viscosity";
    if (status == PointStatus::EosSingular)
      hint = "the particle is compressed towards the EOS singularity: check the impact speed, the contact "
             "stiffness and the time step";
    const bool unsupported = first.code & FAULT_UNSUPPORTED;
    if (status == PointStatus::NonPositiveDensity && unsupported)
      hint = std::string("the particle has too few neighbours for the kernel correction") +
          ((first.code & FAULT_FAILED) ? " and has failed" : "") +
          ": it belongs to an ejected fragment or a torn-off edge, whose continuity update keeps expanding "
          "it (see docs/stability.md, 500 m/s); lower the impact speed, refine the spacing, or reduce the time "
          "step (fix sph/solid/integrate cfl) if the target is not yet fragmenting";
    error->all(FLERR,
               "pair sph/solid: particle {} reached {} (rho/rho0 = {:.6g}{}) at step {}, position ({:.6g}, "
               "{:.6g}, {:.6g}); {}",
               first.tag, erosim::status_text(status), first.value,
               status == PointStatus::NonPositiveDensity ? " before the step" : "", update->ntimestep, first.x[0],
               first.x[1], first.x[2], hint);
  }

  comm_stage = COMM_FWD;
  comm->forward_comm(this, as_flag ? NFWD : NFWD_NO_AS);

  // ---- pass B: forces, viscosity, artificial stress, XSPH
  t_start = MPI_Wtime();
  erosim::ParticleFault clump;    // tag: particle i, code: its partner j, value: r / spacing
  if (dim == 2) varh_flag ? force_pass<2, true>(newton, nlocal, clump) : force_pass<2, false>(newton, nlocal, clump);
  else varh_flag ? force_pass<3, true>(newton, nlocal, clump) : force_pass<3, false>(newton, nlocal, clump);
  busy += MPI_Wtime() - t_start;
  if (clump_flag) {
    erosim::ParticleFault pair_fault;
    if (erosim::gather_fault(world, clump, pair_fault))
      error->all(FLERR,
                 "pair sph/solid: tensile instability: particles {} and {} are {:.6g} x the initial spacing apart "
                 "(limit {}) at step {}, both intact and in tension, at ({:.6g}, {:.6g}, {:.6g}); the SPH "
                 "particles are clumping: switch on the artificial stress ('artificial_stress 0.3 4 spacing' of "
                 "pair_style sph/solid), or refine the spacing",
                 pair_fault.tag, pair_fault.code, pair_fault.value, clump_fraction, update->ntimestep,
                 pair_fault.x[0], pair_fault.x[1], pair_fault.x[2]);
  }
  if (newton) {
    comm_stage = COMM_ACC2;
    comm->reverse_comm(this, NACC2);
  }

  // ---- energy from viscosity and artificial stress, energy tally, XSPH
  // per-atom cost for 'balance ... weight var': this rank's compute time (MPI waits excluded)
  // shared among its atoms, so that a slower core ends up with fewer atoms
  compute_seconds = (compute_seconds > 0.0) ? 0.9 * compute_seconds + 0.1 * busy : busy;
  double *cost = atom->dvector[state_index[COST]];
  const double cost_per_atom = nlocal > 0 ? compute_seconds / nlocal : 0.0;
  for (int i = 0; i < nlocal; i++) {
    cost[i] = cost_per_atom;
    e[i] += dt * (acc2[i][0] + acc2[i][1]);
    eav[i] += dt * acc2[i][0];
    eas[i] += dt * acc2[i][1];
    if (xsph_flag)
      for (int k = 0; k < 3; k++) xsph_dv[3 * i + k] = xsph_eps * acc2[i][2 + k];
    if (eflag) {
      const double ei = mass[i] * e[i];
      if (eflag_global) eng_vdwl += ei;
      if (eflag_atom) eatom[i] += ei;
    }
  }

  if (vflag_fdotr) virial_fdotr_compute();
}

/* ----------------------------------------------------------------------
   pass A: velocity gradient sums over the half list; records the pairs within the support
------------------------------------------------------------------------- */

// DIM 2 leaves out every term with a z separation or z velocity: in plane strain both are zero,
// so those terms add zeros, and the material update reads only the in-plane part of A and B.
// The 3D body keeps the order of its sums: reordering them changes the result in the last digits.
// VARH takes each pair's kernel (of h_ij) and cutoff from its two types; without it, the one kernel
template <int DIM, bool VARH> void PairSPHSolid::gradient_pass(double cut2, int newton, int nlocal)
{
  const int *type = atom->type;
  const int nt1 = atom->ntypes + 1;
  const bool keep_w = as_flag || xsph_flag;    // the force pass needs W(r) itself
  double **x = atom->x;
  double **v = atom->v;
  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;
  int npair = 0;
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const double xi = x[i][0], yi = x[i][1], zi = x[i][2];
    const double vxi = v[i][0], vyi = v[i][1], vzi = v[i][2];
    const double mi = mass[i];
    double *gi = grad[i];
    const int itype_row = VARH ? type[i] * nt1 : 0;
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    for (int jj = 0; jj < jnum; jj++) {
      if constexpr (DIM == 3) {
        const int j = jlist[jj] & NEIGHMASK;
        const double dx = xi - x[j][0], dy = yi - x[j][1], dz = zi - x[j][2];
        const double rsq = dx * dx + dy * dy + dz * dz;
        const erosim::Kernel &kij = VARH ? kernel_pair[itype_row + type[j]] : kernel;
        if (rsq >= (VARH ? cutsq[type[i]][type[j]] : cut2)) continue;
        const double r = sqrt(rsq);
        const double fac = kij.gradient_factor(r);
        if (keep_w) pair_w[npair] = kij.value(r);
        pair_j[npair] = j;
        pair_fac[npair++] = fac;
        const double gx = fac * dx, gy = fac * dy, gz = fac * dz;
        // (x_j - x_i) (x) g_ij = -(d (x) g); symmetric
        const double a0 = -dx * gx, a1 = -dy * gy, a2 = -dz * gz;
        const double a3 = -dx * gy, a4 = -dx * gz, a5 = -dy * gz;
        const double dvx = v[j][0] - vxi, dvy = v[j][1] - vyi, dvz = v[j][2] - vzi;
        const double mj = mass[j];
        gi[0] += mj * a0; gi[1] += mj * a1; gi[2] += mj * a2;
        gi[3] += mj * a3; gi[4] += mj * a4; gi[5] += mj * a5;
        gi[6] += mj * dvx * gx;  gi[7] += mj * dvx * gy;  gi[8] += mj * dvx * gz;
        gi[9] += mj * dvy * gx;  gi[10] += mj * dvy * gy; gi[11] += mj * dvy * gz;
        gi[12] += mj * dvz * gx; gi[13] += mj * dvz * gy; gi[14] += mj * dvz * gz;
        if (newton || j < nlocal) {
          // for j the separation and the kernel gradient both flip: same A term, same B term
          double *gj = grad[j];
          gj[0] += mi * a0; gj[1] += mi * a1; gj[2] += mi * a2;
          gj[3] += mi * a3; gj[4] += mi * a4; gj[5] += mi * a5;
          gj[6] += mi * dvx * gx;  gj[7] += mi * dvx * gy;  gj[8] += mi * dvx * gz;
          gj[9] += mi * dvy * gx;  gj[10] += mi * dvy * gy; gj[11] += mi * dvy * gz;
          gj[12] += mi * dvz * gx; gj[13] += mi * dvz * gy; gj[14] += mi * dvz * gz;
        }
      } else {
        // plane strain: the terms with a z separation or a z velocity are zero and left out
        const int j = jlist[jj] & NEIGHMASK;
        const double dx = xi - x[j][0], dy = yi - x[j][1];
        const double rsq = dx * dx + dy * dy;
        const erosim::Kernel &kij = VARH ? kernel_pair[itype_row + type[j]] : kernel;
        if (rsq >= (VARH ? cutsq[type[i]][type[j]] : cut2)) continue;
        const double r = sqrt(rsq);
        const double fac = kij.gradient_factor(r);
        if (keep_w) pair_w[npair] = kij.value(r);
        pair_j[npair] = j;
        pair_fac[npair++] = fac;
        const double gx = fac * dx, gy = fac * dy;
        const double a0 = -dx * gx, a1 = -dy * gy, a3 = -dx * gy;
        const double dvx = v[j][0] - vxi, dvy = v[j][1] - vyi;
        const double mj = mass[j];
        gi[0] += mj * a0; gi[1] += mj * a1; gi[3] += mj * a3;
        gi[6] += mj * dvx * gx; gi[7] += mj * dvx * gy;
        gi[9] += mj * dvy * gx; gi[10] += mj * dvy * gy;
        if (newton || j < nlocal) {
          double *gj = grad[j];
          gj[0] += mi * a0; gj[1] += mi * a1; gj[3] += mi * a3;
          gj[6] += mi * dvx * gx; gj[7] += mi * dvx * gy;
          gj[9] += mi * dvy * gx; gj[10] += mi * dvy * gy;
        }
      }
    }
    pair_end[ii] = npair;
  }
}

/* ----------------------------------------------------------------------
   pass B: forces, viscosity, artificial stress and XSPH over the pairs of pass A
------------------------------------------------------------------------- */

// DIM 2 computes no z force: in plane strain the z row of P_i and the z separation are zero
template <int DIM, bool VARH> void PairSPHSolid::force_pass(int newton, int nlocal, erosim::ParticleFault &clump)
{
  const int *type = atom->type;
  const int nt1 = atom->ntypes + 1;
  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  tagint *tag = atom->tag;
  const int inum = list->inum;
  const int *ilist = list->ilist;
  double hh = h;
  double eta2 = 0.01 * h * h;
  double wsp = w_spacing, crsq = clump_rsq, cspacing = clump_spacing;
  const int as_n_int = erosim::integer_exponent(as_n);
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const double xi = x[i][0], yi = x[i][1], zi = x[i][2];
    const double vxi = v[i][0], vyi = v[i][1], vzi = v[i][2];
    const double mi = mass[i];
    const double *fi = fwd[i];
    double fxi = 0.0, fyi = 0.0, fzi = 0.0;
    double *acci = acc2[i];
    const int kend = pair_end[ii];
    for (int k = ii > 0 ? pair_end[ii - 1] : 0; k < kend; k++) {
      // the pairs of pass A, within the support, with its kernel factor (and W where needed):
      // positions have not moved
      const int j = pair_j[k];
      const double dx = xi - x[j][0], dy = yi - x[j][1];
      const double dz = (DIM == 3) ? zi - x[j][2] : 0.0;
      const double rsq = dx * dx + dy * dy + dz * dz;
      const double fac = pair_fac[k];
      const double gx = fac * dx, gy = fac * dy, gz = fac * dz;
      const double *fj = fwd[j];
      if constexpr (VARH) {
        const double *pt = &pair_table[PT_N * (type[i] * nt1 + type[j])];
        hh = pt[PT_H];
        eta2 = 0.01 * hh * hh;
        wsp = pt[PT_WSP];
        crsq = pt[PT_CLUMP_RSQ];
        cspacing = pt[PT_CLUMP_SPACING];
      }
      // tensile-instability clumping: one compare per pair, almost never true
      if (rsq < crsq && fi[FWD_CLUMP] > 0.5 && fj[FWD_CLUMP] > 0.5)
        clump.record(tag[i], static_cast<int>(tag[j]), sqrt(rsq) / cspacing, x[i]);
      const double mj = mass[j];
      const double mm = mi * mj;

      // stress
      double px, py, pz = 0.0;
      if constexpr (DIM == 3) {
        px = (fi[0] + fj[0]) * gx + (fi[1] + fj[1]) * gy + (fi[2] + fj[2]) * gz;
        py = (fi[3] + fj[3]) * gx + (fi[4] + fj[4]) * gy + (fi[5] + fj[5]) * gz;
        pz = (fi[6] + fj[6]) * gx + (fi[7] + fj[7]) * gy + (fi[8] + fj[8]) * gz;
      } else {
        px = (fi[0] + fj[0]) * gx + (fi[1] + fj[1]) * gy;
        py = (fi[3] + fj[3]) * gx + (fi[4] + fj[4]) * gy;
      }

      const double dvx = vxi - v[j][0], dvy = vyi - v[j][1];
      const double dvz = (DIM == 3) ? vzi - v[j][2] : 0.0;
      const double vg = dvx * gx + dvy * gy + dvz * gz;    // v_ij . g_ij

      // artificial stress, its work goes to internal energy
      double w = -1.0;
      if (as_flag) {
        w = pair_w[k];
        const double fn = erosim::power(w / wsp, as_n, as_n_int);
        const double *ri = fi + FWD_R, *rj = fj + FWD_R;
        const double rxx = fn * (ri[0] + rj[0]), ryy = fn * (ri[1] + rj[1]), rxy = fn * (ri[3] + rj[3]);
        double qx = rxx * gx + rxy * gy;
        double qy = rxy * gx + ryy * gy;
        double qz = 0.0;
        if constexpr (DIM == 3) {
          const double rzz = fn * (ri[2] + rj[2]), rxz = fn * (ri[4] + rj[4]), ryz = fn * (ri[5] + rj[5]);
          qx += rxz * gz;
          qy += ryz * gz;
          qz = rxz * gx + ryz * gy + rzz * gz;
        }
        px += qx;
        py += qy;
        pz += qz;
        const double work = -0.5 * (dvx * qx + dvy * qy + dvz * qz);
        acci[1] += mj * work;
        if (newton || j < nlocal) acc2[j][1] += mi * work;
      }

      // Monaghan viscosity on approaching pairs
      const double vr = dvx * dx + dvy * dy + dvz * dz;
      if (vr < 0.0 && (av_alpha > 0.0 || av_beta > 0.0)) {
        const double mu = hh * vr / (rsq + eta2);
        const double cbar = 0.5 * (fi[10] + fj[10]);
        const double rhobar = 0.5 * (fi[9] + fj[9]);
        const double fsw = 0.5 * (fi[11] + fj[11]);
        const double piv = fsw * (-av_alpha * cbar * mu + av_beta * mu * mu) / rhobar;
        px -= piv * gx;
        py -= piv * gy;
        pz -= piv * gz;
        const double heat = 0.5 * piv * vg;
        acci[0] += mj * heat;
        if (newton || j < nlocal) acc2[j][0] += mi * heat;
      }

      if (xsph_flag) {
        if (w < 0.0) w = pair_w[k];
        const double s = 2.0 * w / (fi[9] + fj[9]);
        acci[2] -= mj * s * dvx;
        acci[3] -= mj * s * dvy;
        acci[4] -= mj * s * dvz;
        if (newton || j < nlocal) {
          acc2[j][2] += mi * s * dvx;
          acc2[j][3] += mi * s * dvy;
          acc2[j][4] += mi * s * dvz;
        }
      }

      const double fx = mm * px, fy = mm * py, fz = mm * pz;
      fxi += fx;
      fyi += fy;
      fzi += fz;
      if (newton || j < nlocal) {
        f[j][0] -= fx;
        f[j][1] -= fy;
        if constexpr (DIM == 3) f[j][2] -= fz;
      }
    }
    f[i][0] += fxi;
    f[i][1] += fyi;
    if constexpr (DIM == 3) f[i][2] += fzi;
  }
}

/* ---------------------------------------------------------------------- */

void PairSPHSolid::allocate()
{
  allocated = 1;
  const int n = atom->ntypes;
  memory->create(setflag, n + 1, n + 1, "pair:setflag");
  for (int i = 1; i <= n; i++)
    for (int j = i; j <= n; j++) setflag[i][j] = 0;
  memory->create(cutsq, n + 1, n + 1, "pair:cutsq");
  materials.assign(n + 1, Material());
  material_set.assign(n + 1, 0);
  h_given.assign(n + 1, 0.0);
  h_type.assign(n + 1, h);
}

/* ---------------------------------------------------------------------- */

void PairSPHSolid::grow_scratch()
{
  if (atom->nmax <= nmax) return;
  nmax = atom->nmax;
  memory->destroy(grad);
  memory->destroy(fwd);
  memory->destroy(acc2);
  memory->destroy(mass);
  memory->destroy(csound);
  memory->destroy(xsph_dv);
  memory->create(grad, nmax, NGRAD, "sph/solid:grad");
  memory->create(fwd, nmax, NFWD, "sph/solid:fwd");
  memory->create(acc2, nmax, NACC2, "sph/solid:acc2");
  memory->create(mass, nmax, "sph/solid:mass");
  memory->create(csound, nmax, "sph/solid:csound");
  memory->create(xsph_dv, 3 * nmax, "sph/solid:xsph");
  memset(xsph_dv, 0, sizeof(double) * 3 * nmax);
  memset(csound, 0, sizeof(double) * nmax);
}

/* ----------------------------------------------------------------------
   room for the pairs of one step: inum ilist entries, at most npairs pairs
------------------------------------------------------------------------- */

void PairSPHSolid::grow_pairs(int inum, int npairs, bool with_w)
{
  if (inum > inum_max) {
    inum_max = inum;
    memory->destroy(pair_end);
    memory->create(pair_end, inum_max, "sph/solid:pair_end");
  }
  if (npairs > npair_max) {
    npair_max = npairs + npairs / 16;    // room to grow before the next reallocation
    memory->destroy(pair_j);
    memory->destroy(pair_fac);
    memory->create(pair_j, npair_max, "sph/solid:pair_j");
    memory->create(pair_fac, npair_max, "sph/solid:pair_fac");
  }
  if (with_w && npair_w_max < npair_max) {
    npair_w_max = npair_max;
    memory->destroy(pair_w);
    memory->create(pair_w, npair_w_max, "sph/solid:pair_w");
  }
}

/* ----------------------------------------------------------------------
   pair_style sph/solid h [kernel wendland|cubic] [correction yes|no] [viscosity alpha beta]
                          [viscosity_switch volumetric|balsara|none] [artificial_stress eps n spacing] [clump_check fraction spacing|off] [xsph eps]
------------------------------------------------------------------------- */

void PairSPHSolid::settings(int narg, char **arg)
{
  if (narg < 1) error->all(FLERR, "pair_style sph/solid: missing smoothing length h");
  h = utils::numeric(FLERR, arg[0], false, lmp);
  if (!(h > 0.0)) error->all(FLERR, "pair_style sph/solid: smoothing length h = {} must be > 0", h);

  int iarg = 1;
  while (iarg < narg) {
    const std::string key = arg[iarg];
    auto need = [&](int n) {
      if (iarg + n >= narg)
        error->all(FLERR, "pair_style sph/solid: keyword '{}' needs {} value(s)", key, n);
    };
    if (key == "kernel") {
      need(1);
      const std::string k = arg[iarg + 1];
      if (k == "wendland")
        kernel_kind = erosim::KernelKind::WendlandC2;
      else if (k == "cubic")
        kernel_kind = erosim::KernelKind::CubicSpline;
      else
        error->all(FLERR, "pair_style sph/solid: kernel '{}' unknown; allowed: wendland, cubic", k);
      iarg += 2;
    } else if (key == "correction") {
      need(1);
      correction_flag = utils::logical(FLERR, arg[iarg + 1], false, lmp);
      iarg += 2;
    } else if (key == "viscosity") {
      need(2);
      av_alpha = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      av_beta = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
      if (av_alpha < 0.0 || av_alpha > 10.0 || av_beta < 0.0 || av_beta > 20.0)
        error->all(FLERR,
                   "pair_style sph/solid: viscosity alpha = {}, beta = {} out of range; allowed 0 <= alpha "
                   "<= 10, 0 <= beta <= 20",
                   av_alpha, av_beta);
      iarg += 3;
    } else if (key == "viscosity_switch") {
      need(1);
      const std::string k = arg[iarg + 1];
      if (k == "volumetric")
        av_switch = SWITCH_VOLUMETRIC;
      else if (k == "balsara")
        av_switch = SWITCH_BALSARA;
      else if (k == "none")
        av_switch = SWITCH_NONE;
      else
        error->all(FLERR,
                   "pair_style sph/solid: viscosity_switch '{}' unknown; allowed: volumetric, balsara, none", k);
      iarg += 2;
    } else if (key == "artificial_stress") {
      need(3);
      as_eps = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      as_n = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
      as_spacing = utils::numeric(FLERR, arg[iarg + 3], false, lmp);
      if (as_eps < 0.0 || as_eps > 1.0)
        error->all(FLERR, "pair_style sph/solid: artificial_stress epsilon = {} must be in [0, 1]", as_eps);
      if (as_n < 1.0 || as_n > 12.0)
        error->all(FLERR, "pair_style sph/solid: artificial_stress exponent n = {} must be in [1, 12]", as_n);
      if (!(as_spacing > 0.0) || as_spacing >= 2.0 * h)
        error->all(FLERR,
                   "pair_style sph/solid: artificial_stress spacing = {} must be > 0 and below the kernel "
                   "support 2h = {}",
                   as_spacing, 2.0 * h);
      as_flag = as_eps > 0.0;
      iarg += 4;
    } else if (key == "clump_check") {
      need(1);
      if (strcmp(arg[iarg + 1], "off") == 0) {
        clump_flag = 0;
        iarg += 2;
      } else {
        need(2);
        clump_fraction = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
        clump_spacing = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
        if (!(clump_fraction > 0.0 && clump_fraction < 1.0))
          error->all(FLERR, "pair_style sph/solid: clump_check fraction = {} must be in (0, 1)", clump_fraction);
        if (!(clump_spacing > 0.0) || clump_spacing >= 2.0 * h)
          error->all(FLERR,
                     "pair_style sph/solid: clump_check spacing = {} must be > 0 and below the kernel support "
                     "2h = {}",
                     clump_spacing, 2.0 * h);
        clump_flag = 1;
        iarg += 3;
      }
    } else if (key == "xsph") {
      need(1);
      xsph_eps = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (xsph_eps < 0.0 || xsph_eps > 1.0)
        error->all(FLERR, "pair_style sph/solid: xsph epsilon = {} must be in [0, 1]", xsph_eps);
      xsph_flag = xsph_eps > 0.0;
      iarg += 2;
    } else {
      error->all(FLERR,
                 "pair_style sph/solid: unknown keyword '{}'; allowed: kernel, correction, viscosity, "
                 "viscosity_switch, artificial_stress, clump_check, xsph",
                 key);
    }
  }
  cut_global = 2.0 * h;
  clump_rsq = clump_flag ? erosim::clump_distance_squared(clump_fraction, clump_spacing) : 0.0;
  if (domain->box_exist) create_state_fix();
}

/* ----------------------------------------------------------------------
   pair_coeff I I density rho0 shear G eos ... [strength ...] [rate ...] [thermal ...] [damage ...]
              [smoothing h_I]
------------------------------------------------------------------------- */

void PairSPHSolid::coeff(int narg, char **arg)
{
  if (narg < 3) error->all(FLERR, "pair_coeff sph/solid: expected 'pair_coeff I I keyword values ...'");
  if (!allocated) allocate();
  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);
  if (ilo != jlo || ihi != jhi)
    error->all(FLERR,
               "pair_coeff sph/solid: give one material per type as 'pair_coeff I I ...'; interactions "
               "between types follow from their two materials");
  for (int i = ilo; i <= ihi; i++) parse_material(i, narg, arg, 2);
  for (int i = ilo; i <= ihi; i++) {
    material_set[i] = 1;
    for (int j = 1; j <= atom->ntypes; j++)
      if (material_set[j]) setflag[std::min(i, j)][std::max(i, j)] = 1;
  }
}

/* ---------------------------------------------------------------------- */

void PairSPHSolid::parse_material(int itype, int narg, char **arg, int iarg)
{
  Material m;
  bool have_density = false, have_shear = false, have_eos = false;
  while (iarg < narg) {
    const std::string key = arg[iarg];
    auto num = [&](int k) { return utils::numeric(FLERR, arg[iarg + k], false, lmp); };
    auto need = [&](int n) {
      if (iarg + n >= narg)
        error->all(FLERR, "pair_coeff sph/solid: keyword '{}' needs {} value(s)", key, n);
    };
    if (key == "smoothing") {
      need(1);
      const double hi = num(1);
      if (!(hi > 0.0) || !(hi >= h / 16.0 && hi <= 16.0 * h))
        error->all(FLERR,
                   "pair_coeff sph/solid: type {}: smoothing h = {} out of range; allowed: from h/16 to 16 h of "
                   "the pair_style (h = {})",
                   itype, hi, h);
      h_given[itype] = hi;
      iarg += 2;
    } else if (key == "density") {
      need(1);
      m.rho0 = num(1);
      have_density = true;
      iarg += 2;
    } else if (key == "shear") {
      need(1);
      m.shear_modulus = num(1);
      have_shear = true;
      iarg += 2;
    } else if (key == "eos") {
      need(1);
      const std::string kind = arg[iarg + 1];
      if (kind == "linear") {
        need(2);
        m.eos.kind = erosim::EosKind::Linear;
        m.eos.K = num(2);
        iarg += 3;
      } else if (kind == "mie_gruneisen" || kind == "mie_gruneisen/reference") {
        need(4);
        m.eos.kind = erosim::EosKind::MieGruneisen;
        m.eos.c0 = num(2);
        m.eos.S1 = num(3);
        m.eos.gamma0 = num(4);
        m.eos.reference_form = (kind == "mie_gruneisen/reference");
        iarg += 5;
      } else {
        error->all(FLERR,
                   "pair_coeff sph/solid: eos '{}' unknown; allowed: linear K, mie_gruneisen c0 S1 gamma0, "
                   "mie_gruneisen/reference c0 S1 gamma0",
                   kind);
      }
      have_eos = true;
    } else if (key == "strength") {
      need(1);
      const std::string kind = arg[iarg + 1];
      if (kind == "elastic") {
        m.strength.kind = erosim::StrengthKind::Elastic;
        iarg += 2;
      } else if (kind == "plastic") {
        need(2);
        m.strength.kind = erosim::StrengthKind::PerfectlyPlastic;
        m.strength.sigma_y = num(2);
        iarg += 3;
      } else if (kind == "johnson_cook") {
        need(7);
        m.strength.kind = erosim::StrengthKind::JohnsonCook;
        m.strength.A = num(2);
        m.strength.B = num(3);
        m.strength.n = num(4);
        m.strength.m = num(5);
        m.strength.T_ref = num(6);
        m.strength.T_melt = num(7);
        iarg += 8;
      } else {
        error->all(FLERR,
                   "pair_coeff sph/solid: strength '{}' unknown; allowed: elastic, plastic sigma_y, "
                   "johnson_cook A B n m T_ref T_melt",
                   kind);
      }
    } else if (key == "rate") {
      need(1);
      const std::string kind = arg[iarg + 1];
      if (kind == "none") {
        m.strength.rate = erosim::RateModel::None;
        iarg += 2;
      } else if (kind == "johnson_cook") {
        need(3);
        m.strength.rate = erosim::RateModel::JohnsonCook;
        m.strength.C = num(2);
        m.strength.epdot0 = num(3);
        iarg += 4;
      } else if (kind == "cowper_symonds") {
        need(3);
        m.strength.rate = erosim::RateModel::CowperSymonds;
        m.strength.D = num(2);
        m.strength.P = num(3);
        iarg += 4;
      } else {
        error->all(FLERR,
                   "pair_coeff sph/solid: rate '{}' unknown; allowed: none, johnson_cook C epdot0, "
                   "cowper_symonds D P",
                   kind);
      }
    } else if (key == "thermal") {
      need(1);
      if (std::string(arg[iarg + 1]) == "off") {
        m.thermal_softening = false;
        iarg += 2;
      } else {
        need(2);
        m.thermal_softening = true;
        m.specific_heat = num(1);
        m.taylor_quinney = num(2);
        iarg += 3;
      }
    } else if (key == "damage") {
      need(1);
      const std::string kind = arg[iarg + 1];
      if (kind == "none") {
        m.damage.enabled = false;
        iarg += 2;
      } else if (kind == "johnson_cook") {
        need(7);
        m.damage.enabled = true;
        m.damage.D1 = num(2);
        m.damage.D2 = num(3);
        m.damage.D3 = num(4);
        m.damage.D4 = num(5);
        m.damage.D5 = num(6);
        m.damage.epdot0 = num(7);
        iarg += 8;
      } else {
        error->all(FLERR,
                   "pair_coeff sph/solid: damage '{}' unknown; allowed: none, johnson_cook D1 D2 D3 D4 D5 "
                   "epdot0",
                   kind);
      }
    } else {
      error->all(FLERR,
                 "pair_coeff sph/solid: unknown keyword '{}'; allowed: density, shear, eos, strength, rate, "
                 "thermal, damage, smoothing",
                 key);
    }
  }
  if (!have_density) error->all(FLERR, "pair_coeff sph/solid: type {} is missing keyword 'density'", itype);
  if (!have_shear) error->all(FLERR, "pair_coeff sph/solid: type {} is missing keyword 'shear'", itype);
  if (!have_eos) error->all(FLERR, "pair_coeff sph/solid: type {} is missing keyword 'eos'", itype);
  const std::string problem = erosim::check_material(m);
  if (!problem.empty()) error->all(FLERR, "pair_coeff sph/solid: type {}: {}", itype, problem);
  materials[itype] = m;
}

/* ---------------------------------------------------------------------- */

void PairSPHSolid::init_style()
{
  if (!atom->rmass_flag && !atom->mass_setflag)
    error->all(FLERR, "pair sph/solid: needs per-atom masses (rmass) or a mass for every type");
  if (!comm->ghost_velocity)
    error->all(FLERR, "pair sph/solid: needs ghost velocities; add 'comm_modify vel yes'");
  for (int i = 1; i <= atom->ntypes; i++)
    if (!material_set[i])
      error->all(FLERR, "pair sph/solid: type {} has no material; give 'pair_coeff {} {} ...'", i, i, i);
  kernel = erosim::Kernel(kernel_kind, domain->dimension, h);
  if (as_flag) w_spacing = kernel.value(as_spacing);
  setup_type_pairs();
  create_state_fix();
  find_state_vectors();
  neighbor->add_request(this);
}

/* ---------------------------------------------------------------------- */

double PairSPHSolid::init_one(int i, int j)
{
  if (!material_set[i] || !material_set[j])
    error->all(FLERR, "pair sph/solid: type {} has no material", material_set[i] ? j : i);
  // each pair of types within its own support 2 h_ij: the neighbour lists of a graded target
  // hold no more pairs than its finest and coarsest parts need
  return h_type[i] + h_type[j];
}

/* ----------------------------------------------------------------------
   per-type smoothing lengths and, per pair of types, the kernel of h_ij = (h_I + h_J) / 2 and
   the artificial-stress and clumping scales, which grow with h_ij like the local spacing
------------------------------------------------------------------------- */

void PairSPHSolid::setup_type_pairs()
{
  const int n = atom->ntypes, nt1 = n + 1;
  h_type.assign(nt1, h);
  varh_flag = 0;
  double hmax = h;
  for (int i = 1; i <= n; i++) {
    if (i < static_cast<int>(h_given.size()) && h_given[i] > 0.0) h_type[i] = h_given[i];
    if (std::fabs(h_type[i] - h) > 1.0e-12 * h) varh_flag = 1;
    hmax = std::max(hmax, h_type[i]);
  }
  cut_global = 2.0 * hmax;
  kernel_pair.assign(static_cast<size_t>(nt1) * nt1, kernel);
  pair_table.assign(static_cast<size_t>(PT_N) * nt1 * nt1, 0.0);
  for (int i = 1; i <= n; i++)
    for (int j = 1; j <= n; j++) {
      const double hij = 0.5 * (h_type[i] + h_type[j]);
      const double scale = hij / h;
      erosim::Kernel &k = kernel_pair[i * nt1 + j];
      k = erosim::Kernel(kernel_kind, domain->dimension, hij);
      double *pt = &pair_table[PT_N * (i * nt1 + j)];
      pt[PT_H] = hij;
      pt[PT_WSP] = as_flag ? k.value(as_spacing * scale) : 1.0;
      pt[PT_CLUMP_SPACING] = clump_spacing * scale;
      pt[PT_CLUMP_RSQ] = clump_flag ? erosim::clump_distance_squared(clump_fraction, clump_spacing * scale) : 0.0;
    }
}

/* ---------------------------------------------------------------------- */

void PairSPHSolid::write_restart(FILE *fp)
{
  write_restart_settings(fp);
  for (int i = 1; i <= atom->ntypes; i++) {
    fwrite(&material_set[i], sizeof(int), 1, fp);
    if (material_set[i]) fwrite(&materials[i], sizeof(Material), 1, fp);
    fwrite(&h_given[i], sizeof(double), 1, fp);
  }
}

/* ---------------------------------------------------------------------- */

void PairSPHSolid::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();
  const int me = comm->me;
  for (int i = 1; i <= atom->ntypes; i++) {
    if (me == 0) utils::sfread(FLERR, &material_set[i], sizeof(int), 1, fp, nullptr, error);
    MPI_Bcast(&material_set[i], 1, MPI_INT, 0, world);
    if (material_set[i]) {
      if (me == 0) utils::sfread(FLERR, &materials[i], sizeof(Material), 1, fp, nullptr, error);
      MPI_Bcast(&materials[i], sizeof(Material), MPI_BYTE, 0, world);
    }
    if (me == 0) utils::sfread(FLERR, &h_given[i], sizeof(double), 1, fp, nullptr, error);
    MPI_Bcast(&h_given[i], 1, MPI_DOUBLE, 0, world);
  }
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) setflag[i][j] = material_set[i] && material_set[j];
}

/* ---------------------------------------------------------------------- */

void PairSPHSolid::write_restart_settings(FILE *fp)
{
  const int kk = static_cast<int>(kernel_kind);
  fwrite(&h, sizeof(double), 1, fp);
  fwrite(&kk, sizeof(int), 1, fp);
  fwrite(&correction_flag, sizeof(int), 1, fp);
  fwrite(&av_alpha, sizeof(double), 1, fp);
  fwrite(&av_beta, sizeof(double), 1, fp);
  fwrite(&av_switch, sizeof(int), 1, fp);
  fwrite(&as_flag, sizeof(int), 1, fp);
  fwrite(&as_eps, sizeof(double), 1, fp);
  fwrite(&as_n, sizeof(double), 1, fp);
  fwrite(&as_spacing, sizeof(double), 1, fp);
  fwrite(&xsph_flag, sizeof(int), 1, fp);
  fwrite(&xsph_eps, sizeof(double), 1, fp);
  fwrite(&clump_flag, sizeof(int), 1, fp);
  fwrite(&clump_fraction, sizeof(double), 1, fp);
  fwrite(&clump_spacing, sizeof(double), 1, fp);
}

/* ---------------------------------------------------------------------- */

void PairSPHSolid::read_restart_settings(FILE *fp)
{
  int kk = 0;
  if (comm->me == 0) {
    utils::sfread(FLERR, &h, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &kk, sizeof(int), 1, fp, nullptr, error);
    utils::sfread(FLERR, &correction_flag, sizeof(int), 1, fp, nullptr, error);
    utils::sfread(FLERR, &av_alpha, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &av_beta, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &av_switch, sizeof(int), 1, fp, nullptr, error);
    utils::sfread(FLERR, &as_flag, sizeof(int), 1, fp, nullptr, error);
    utils::sfread(FLERR, &as_eps, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &as_n, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &as_spacing, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &xsph_flag, sizeof(int), 1, fp, nullptr, error);
    utils::sfread(FLERR, &xsph_eps, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &clump_flag, sizeof(int), 1, fp, nullptr, error);
    utils::sfread(FLERR, &clump_fraction, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &clump_spacing, sizeof(double), 1, fp, nullptr, error);
  }
  MPI_Bcast(&h, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&kk, 1, MPI_INT, 0, world);
  MPI_Bcast(&correction_flag, 1, MPI_INT, 0, world);
  MPI_Bcast(&av_alpha, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&av_beta, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&av_switch, 1, MPI_INT, 0, world);
  MPI_Bcast(&as_flag, 1, MPI_INT, 0, world);
  MPI_Bcast(&as_eps, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&as_n, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&as_spacing, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&xsph_flag, 1, MPI_INT, 0, world);
  MPI_Bcast(&xsph_eps, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&clump_flag, 1, MPI_INT, 0, world);
  MPI_Bcast(&clump_fraction, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&clump_spacing, 1, MPI_DOUBLE, 0, world);
  clump_rsq = clump_flag ? erosim::clump_distance_squared(clump_fraction, clump_spacing) : 0.0;
  kernel_kind = static_cast<erosim::KernelKind>(kk);
  cut_global = 2.0 * h;
  // the state fix is created later (pair_style re-issued or init_style), once read_restart has
  // read the atoms: only a fix created after that gets its per-atom restart data back
}

/* ---------------------------------------------------------------------- */

int PairSPHSolid::pack_forward_comm(int n, int *list, double *buf, int /*pbc_flag*/, int * /*pbc*/)
{
  const int nf = as_flag ? NFWD : NFWD_NO_AS;
  int m = 0;
  for (int k = 0; k < n; k++) {
    const double *src = fwd[list[k]];
    for (int c = 0; c < nf; c++) buf[m++] = src[c];
  }
  return m;
}

/* ---------------------------------------------------------------------- */

void PairSPHSolid::unpack_forward_comm(int n, int first, double *buf)
{
  const int nf = as_flag ? NFWD : NFWD_NO_AS;
  int m = 0;
  for (int i = first; i < first + n; i++)
    for (int c = 0; c < nf; c++) fwd[i][c] = buf[m++];
}

/* ---------------------------------------------------------------------- */

int PairSPHSolid::pack_reverse_comm(int n, int first, double *buf)
{
  double **src = (comm_stage == COMM_GRAD) ? grad : acc2;
  const int nc = (comm_stage == COMM_GRAD) ? NGRAD : NACC2;
  int m = 0;
  for (int i = first; i < first + n; i++)
    for (int c = 0; c < nc; c++) buf[m++] = src[i][c];
  return m;
}

/* ---------------------------------------------------------------------- */

void PairSPHSolid::unpack_reverse_comm(int n, int *list, double *buf)
{
  double **dst = (comm_stage == COMM_GRAD) ? grad : acc2;
  const int nc = (comm_stage == COMM_GRAD) ? NGRAD : NACC2;
  int m = 0;
  for (int k = 0; k < n; k++) {
    double *d = dst[list[k]];
    for (int c = 0; c < nc; c++) d[c] += buf[m++];
  }
}

/* ---------------------------------------------------------------------- */

void *PairSPHSolid::extract(const char *str, int &dim)
{
  dim = 0;
  if (strcmp(str, "h") == 0) return (void *) &h;
  if (strcmp(str, "cut") == 0) return (void *) &cut_global;
  return nullptr;
}

/* ---------------------------------------------------------------------- */

double PairSPHSolid::memory_usage()
{
  return static_cast<double>(nmax) * (NGRAD + NFWD + NACC2 + 5) * sizeof(double) +
      static_cast<double>(npair_max) * (sizeof(int) + sizeof(double)) + static_cast<double>(npair_w_max) * sizeof(double) +
      static_cast<double>(inum_max) * sizeof(int);
}

/* ----------------------------------------------------------------------
   per-particle state lives in custom per-atom vectors of an internal fix property/atom, so it
   migrates with atoms, is written to restart files and can be dumped as d_sph_* by name
------------------------------------------------------------------------- */

void PairSPHSolid::create_state_fix()
{
  if (modify->get_fix_by_id(STATE_FIX_ID)) return;
  std::string cmd = std::string(STATE_FIX_ID) + " all property/atom";
  for (const char *name : state_names) cmd += std::string(" d_") + name;
  cmd += " d2_sph_s 6 ghost no";
  modify->add_fix(cmd);
  state_index_ok = 0;
}

/* ---------------------------------------------------------------------- */

void PairSPHSolid::find_state_vectors()
{
  int flag, cols;
  for (int k = 0; k < NSTATE; k++) {
    state_index[k] = atom->find_custom(state_names[k], flag, cols);
    if (state_index[k] < 0 || flag != 1 || cols != 0)
      error->all(FLERR, "pair sph/solid: per-atom state vector {} is missing or has the wrong kind", state_names[k]);
  }
  stress_index = atom->find_custom("sph_s", flag, cols);
  if (stress_index < 0 || flag != 1 || cols != 6)
    error->all(FLERR, "pair sph/solid: per-atom stress array sph_s is missing or has the wrong kind");
  state_index_ok = 1;
}

/* ---------------------------------------------------------------------- */

const Material *PairSPHSolid::material(int itype) const
{
  if (itype < 1 || itype >= static_cast<int>(materials.size()) || !material_set[itype]) return nullptr;
  return &materials[itype];
}

/* ---------------------------------------------------------------------- */

double *PairSPHSolid::state_vector(int which) const
{
  if (!state_index_ok || which < 0 || which >= NSTATE) return nullptr;
  return atom->dvector[state_index[which]];
}

/* ---------------------------------------------------------------------- */

double *PairSPHSolid::deviatoric_stress(int i) const
{
  if (!state_index_ok) return nullptr;
  return atom->darray[stress_index][i];
}
