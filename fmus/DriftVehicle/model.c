/* DriftVehicle equations: planar van body, speed hold, four Magic Formula tyres with
 * relaxation, a steering degree of freedom with LuGre stick-slip friction, kingpin moments from
 * the 3-D steering-axis geometry, a rear solid axle with axle-steer coupling, road crown and
 * side wind. ISO 8855 axes (x forward, y left, z up). Design: shared/design/plant.md; the
 * parameters' reasoning: fmus/README.md. No FMI dependency (see model.h).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "model.h"
#include "tyre.h"

#define P(name) (m->v[VR_##name])
#define DEG (DV_PI / 180.0)
#define GRAV 9.80665

enum { FL = 0, FR = 1, RL = 2, RR = 3 };

dv_model *dv_new(void)
{
    dv_model *m = (dv_model *)calloc(1, sizeof(dv_model));
    if (m) dv_reset(m);
    return m;
}

void dv_free(dv_model *m) { free(m); }

void dv_reset(dv_model *m)
{
    memset(m->v, 0, sizeof(m->v));
    for (int i = 0; i < DV_N_VARS; i++) m->v[DV_VARS[i].vr] = DV_VARS[i].start;
    m->time = 0.0;
    m->initialized = 0;
    memset(&m->c, 0, sizeof(m->c));
    m->message[0] = '\0';
}

static void cross(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

static double dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Rodrigues rotation of v about the unit axis k by the angle whose cosine and sine are c, s. */
static void rotate(const double k[3], double c, double s, const double v[3], double out[3])
{
    double kxv[3], kv = dot(k, v);
    cross(k, v, kxv);
    for (int i = 0; i < 3; i++) out[i] = v[i] * c + kxv[i] * s + k[i] * kv * (1.0 - c);
}

static void steering_axis(dv_model *m, int side, double caster_deg)
{
    /* side 0 = left (+y), 1 = right. The hardpoints give the strut at hardpoint_caster: the
     * axis through the lower ball joint, its top rearward (-x) by that caster and inboard by
     * the kingpin inclination, the wheel centre ball_joint_x behind the joint, ball_joint_inboard
     * outboard of it and wheel_centre_height - ball_joint_height above it. A caster error is the
     * top mount's position: strut, knuckle and wheel turn as one body about the lower ball joint
     * (about body y) by the difference, so the wheel centre and contact point move with the
     * strut (fmus/README.md, "Caster: a top-mount rotation"). */
    double sy = side == 0 ? 1.0 : -1.0;
    double d[3] = {-tan(P(hardpoint_caster) * DEG), -sy * tan(P(kingpin_inclination) * DEG), 1.0};
    double centre[3] = {-P(ball_joint_x), sy * P(ball_joint_inboard),
                        P(wheel_centre_height) - P(ball_joint_height)};
    double n = sqrt(dot(d, d)), ey[3] = {0.0, 1.0, 0.0};
    double turn = -(caster_deg - P(hardpoint_caster)) * DEG;  /* about +y, + = top forward */
    for (int i = 0; i < 3; i++) d[i] /= n;
    rotate(ey, cos(turn), sin(turn), d, m->c.axis[side]);
    rotate(ey, cos(turn), sin(turn), centre, m->c.centre[side]);
}

/* Contact point, relative to the lower ball joint, of the wheel turned by the angle (cosine c,
 * sine s) about the steering axis k: the lowest point of a rigid wheel of radius R whose centre
 * and spin axis turn with the knuckle, C - R zp/|zp| with zp the vertical projected into the
 * wheel plane. Its drop below the unturned wheel's is the lift of the body (fmus/README.md,
 * "Kingpin-inclination lift"). Camber is left out of the wheel plane, as everywhere in the
 * kinematics. */
static void contact_point(const double k[3], double c, double s, const double centre[3],
                          double R, double out[3])
{
    double ey[3] = {0.0, 1.0, 0.0}, C[3], n[3];
    rotate(k, c, s, centre, C);
    rotate(k, c, s, ey, n);
    double zp[3] = {-n[2] * n[0], -n[2] * n[1], 1.0 - n[2] * n[2]};
    double len = sqrt(dot(zp, zp));
    for (int i = 0; i < 3; i++) out[i] = C[i] - R * zp[i] / len;
}

int dv_initialize(dv_model *m)
{
    dv_consts *c = &m->c;
    c->g = GRAV;
    c->m = P(mass);
    c->L = P(wheelbase);
    c->b = c->L * P(front_axle_load_share);  /* CG to rear axle */
    c->a = c->L - c->b;                        /* CG to front axle */
    c->Iz = P(yaw_inertia_factor) * c->m * c->a * c->b;
    c->h = P(cg_height);
    c->tf = P(track_front);
    c->tr = P(track_rear);
    double wx[4] = {c->a, c->a, -c->b, -c->b};
    /* the axles' load centres left of the centreline: the rear's at e, the front's at e + ef;
     * the CG at their load-weighted mean, e + ef b / L */
    const double ef = P(front_axle_lateral_offset);
    const double e_front = P(cg_lateral_offset) + ef, e_rear = P(cg_lateral_offset);
    const double e = e_rear + ef * c->b / c->L;  /* CG left of the centreline */
    double wy[4] = {0.5 * c->tf - e, -0.5 * c->tf - e, 0.5 * c->tr - e, -0.5 * c->tr - e};
    double axle_steer = P(rear_axle_steer_coupling) * 0.5 * (P(camber_rl) - P(camber_rr)) * DEG;
    double heading[4] = {-P(toe_fl) * DEG, P(toe_fr) * DEG,
                         -P(toe_rl) * DEG + axle_steer, P(toe_rr) * DEG + axle_steer};
    double gamma[4] = {P(camber_fl) * DEG, -P(camber_fr) * DEG,
                       P(camber_rl) * DEG, -P(camber_rr) * DEG};
    double W = c->m * GRAV;
    /* static loads: each axle's share split by the CG's lateral position (moments about the
     * axle's centre line: left - right = 2 e / track of the axle load) */
    double Wf = W * c->b / c->L, Wr = W * c->a / c->L;
    double Fzs[4] = {Wf * (0.5 + e_front / c->tf), Wf * (0.5 - e_front / c->tf),
                     Wr * (0.5 + e_rear / c->tr), Wr * (0.5 - e_rear / c->tr)};
    for (int i = 0; i < 4; i++) {
        c->wx[i] = wx[i];
        c->wy[i] = wy[i];
        c->toe_heading[i] = heading[i];
        c->gamma[i] = gamma[i];
        c->Fz_static[i] = Fzs[i];
    }
    steering_axis(m, 0, P(caster_fl));
    steering_axis(m, 1, P(caster_fr));

    /* initial states: straight ahead at the set speed, steering at rest */
    P(x) = 0.0;
    P(y) = 0.0;
    P(yaw) = 0.0;
    P(longitudinal_velocity) = P(speed_set);
    P(lateral_velocity) = 0.0;
    P(yaw_rate) = 0.0;
    P(steering_wheel_angle_rad) = (P(steering_locked) != 0.0 ? P(steering_lock_angle)
                                                             : P(steering_wheel_angle_start)) * DEG;
    P(steering_wheel_rate) = 0.0;
    P(friction_bristle) = 0.0;
    P(speed_error_integral) = 0.0;
    /* relaxed slips start at the kinematic slip: no start-up transient from the toe */
    double delta = P(steering_wheel_angle_rad) / P(steering_ratio);
    unsigned lag[4] = {VR_slip_lag_fl, VR_slip_lag_fr, VR_slip_lag_rl, VR_slip_lag_rr};
    for (int i = 0; i < 4; i++) m->v[lag[i]] = heading[i] + (i < 2 ? delta : 0.0);
    m->time = 0.0;
    m->initialized = 1;
    dv_derivatives(m);
    return dv_check_states(m);
}

/* Speed controller: feed-forward of the resistances plus PI on the speed error. */
static double drive_force(const dv_model *m, double u, double *ax_est)
{
    const dv_consts *c = &m->c;
    double drag = 0.5 * P(air_density) * P(drag_area) * u * fabs(u);
    double roll = P(rolling_resistance) * c->m * GRAV;
    double acc = P(speed_gain_p) * (P(speed_set) - u) + P(speed_gain_i) * P(speed_error_integral);
    *ax_est = acc;
    return drag + roll + c->m * acc;
}

/* LuGre friction (Canudas de Wit et al. 1995): returns the friction torque and dz/dt. */
static double lugre(const dv_model *m, double w, double z, double *dz)
{
    double Tc = P(steering_friction);
    double Ts = fmax(P(steering_stiction), Tc);
    if (Ts <= 0.0) {
        *dz = -z * 100.0;  /* no friction: any bristle deflection decays */
        return 0.0;
    }
    double ws = P(steering_stribeck_rate);
    double gw = Tc + (Ts - Tc) * exp(-(w / ws) * (w / ws));
    double s0 = P(steering_bristle_stiffness);
    *dz = w - s0 * fabs(w) * z / gw;
    return s0 * z + P(steering_bristle_damping) * (*dz);
}

void dv_derivatives(dv_model *m)
{
    const dv_consts *c = &m->c;
    const double u = P(longitudinal_velocity), v = P(lateral_velocity), r = P(yaw_rate);
    const double psi = P(yaw);
    const double crown = P(road_crown) * DEG;
    const int locked = P(steering_locked) != 0.0;
    const double th = locked ? P(steering_lock_angle) * DEG : P(steering_wheel_angle_rad);
    const double w = locked ? 0.0 : P(steering_wheel_rate);
    const double delta = th / P(steering_ratio);

    double ax_est;
    double Fd = drive_force(m, u, &ax_est);
    double ay_est = u * r;

    /* quasi-static loads: crown tilts gravity; longitudinal and lateral transfer from CG height */
    double cz = cos(crown), gy = -GRAV * sin(crown);   /* gravity along body y (down-slope) */
    double dFx = c->m * ax_est * c->h / c->L;           /* front to rear, total */
    double Q = c->m * (ay_est - gy) * c->h;             /* roll moment to be carried, N.m */
    double sf = P(roll_stiffness_front_share);
    double Fz[4];
    Fz[FL] = c->Fz_static[FL] * cz - 0.5 * dFx - Q * sf / c->tf;
    Fz[FR] = c->Fz_static[FR] * cz - 0.5 * dFx + Q * sf / c->tf;
    Fz[RL] = c->Fz_static[RL] * cz + 0.5 * dFx - Q * (1.0 - sf) / c->tr;
    Fz[RR] = c->Fz_static[RR] * cz + 0.5 * dFx + Q * (1.0 - sf) / c->tr;

    dv_tyre_scales ts = {P(tyre_cornering_scale), P(tyre_camber_scale), P(tyre_trail_scale),
                         P(tyre_camber_torque_scale), P(tyre_friction_scale),
                         P(tyre_relaxation_scale), P(tyre_unloaded_radius)};
    const unsigned lagvr[4] = {VR_slip_lag_fl, VR_slip_lag_fr, VR_slip_lag_rl, VR_slip_lag_rr};
    const unsigned dlagvr[4] = {VR_der_slip_lag_fl, VR_der_slip_lag_fr, VR_der_slip_lag_rl,
                                VR_der_slip_lag_rr};
    const unsigned fyvr[4] = {VR_Fy_fl, VR_Fy_fr, VR_Fy_rl, VR_Fy_rr};
    const unsigned fzvr[4] = {VR_Fz_fl, VR_Fz_fr, VR_Fz_rl, VR_Fz_rr};
    const unsigned mzvr[4] = {VR_Mz_fl, VR_Mz_fr, VR_Mz_rl, VR_Mz_rr};
    const unsigned savr[4] = {VR_slip_angle_fl, VR_slip_angle_fr, VR_slip_angle_rl,
                              VR_slip_angle_rr};
    const unsigned trailvr[2] = {VR_mechanical_trail_fl, VR_mechanical_trail_fr};
    const unsigned liftvr[2] = {VR_kingpin_lift_fl, VR_kingpin_lift_fr};
    const double res_f[4] = {P(residual_force_fl), P(residual_force_fr), P(residual_force_rl),
                             P(residual_force_rr)};
    const double res_t[4] = {P(residual_torque_fl), P(residual_torque_fr),
                             P(residual_torque_rl), P(residual_torque_rr)};
    const double Fz0 = 3800.0;  /* nominal load of the tyre set (residuals scale with load) */

    double sumFx = 0.0, sumFy = 0.0, sumMz = 0.0, kingpin = 0.0;
    for (int i = 0; i < 4; i++) {
        double hd = c->toe_heading[i] + (i < 2 ? delta : 0.0);
        double vxi = u - r * c->wy[i], vyi = v + r * c->wx[i];
        double alpha = hd - atan2(vyi, vxi);
        double fz = fmax(Fz[i], 50.0);   /* wheel lift is outside the model's range */
        dv_tyre_out to;
        /* the front tyres' pneumatic trails split by front_trail_asymmetry (0: mirror-symmetric
         * tyres; fmus/README.md, "Front trail asymmetry") */
        dv_tyre_scales tsi = ts;
        if (i == FL) tsi.ltr *= 1.0 + P(front_trail_asymmetry);
        if (i == FR) tsi.ltr *= 1.0 - P(front_trail_asymmetry);
        dv_tyre_lateral(&tsi, m->v[lagvr[i]], c->gamma[i], fz, &to);
        double Fy = to.Fy + res_f[i] * fz / Fz0;
        double Mz = to.Mz + res_t[i] * fz / Fz0;
        double Fx = (i < 2 ? 0.5 * Fd : 0.0) - P(rolling_resistance) * fz;
        double speed_i = sqrt(vxi * vxi + vyi * vyi);
        m->v[dlagvr[i]] = speed_i / to.sigma * (alpha - m->v[lagvr[i]]);
        double ch = cos(hd), sh = sin(hd);
        double Fxb = Fx * ch - Fy * sh, Fyb = Fx * sh + Fy * ch;
        sumFx += Fxb;
        sumFy += Fyb;
        sumMz += c->wx[i] * Fyb - c->wy[i] * Fxb + Mz;
        if (i < 2) {
            /* moment of the whole contact force and the aligning moment about the wheel's own
             * steering axis, at the contact point of the wheel turned about that axis */
            double rr[3], F[3] = {Fxb, Fyb, fz}, M[3];
            const double *k = c->axis[i];
            contact_point(k, ch, sh, c->centre[i], P(wheel_centre_height), rr);
            cross(rr, F, M);
            M[2] += Mz;
            kingpin += dot(M, k);
            /* the axis meets the ground (the contact point's height) ahead of it by the trail */
            double ground = rr[2] / k[2];
            m->v[trailvr[i]] = (k[0] * ground - rr[0]) * ch + (k[1] * ground - rr[1]) * sh;
            m->v[liftvr[i]] = c->centre[i][2] - P(wheel_centre_height) - rr[2];
        }
        m->v[fyvr[i]] = Fy;
        m->v[fzvr[i]] = fz;
        m->v[mzvr[i]] = Mz;
        m->v[savr[i]] = alpha / DEG;
    }
    double wind = P(wind_force);
    double drag = 0.5 * P(air_density) * P(drag_area) * u * fabs(u);
    double du = (sumFx - drag) / c->m + v * r;
    double dv = (sumFy + wind + c->m * gy) / c->m - u * r;
    double dr = (sumMz + wind * P(wind_cp_x)) / c->Iz;

    P(der_x) = u * cos(psi) - v * sin(psi);
    P(der_y) = u * sin(psi) + v * cos(psi);
    P(der_yaw) = r;
    P(der_longitudinal_velocity) = du;
    P(der_lateral_velocity) = dv;
    P(der_yaw_rate) = dr;
    P(der_speed_error_integral) = P(speed_set) - u;

    /* steering: the kingpin moment reaches the steering wheel through the ratio */
    double dz = 0.0, Tf = 0.0, dw = 0.0;
    if (!locked) {
        Tf = lugre(m, w, P(friction_bristle), &dz);
        dw = (P(driver_torque) + kingpin / P(steering_ratio) - P(steering_damping) * w
              - P(steering_centring_stiffness) * th - Tf)
             / P(steering_inertia);
    }
    P(der_steering_wheel_angle_rad) = w;
    P(der_steering_wheel_rate) = dw;
    P(der_friction_bristle) = dz;

    P(speed) = sqrt(u * u + v * v);
    P(lateral_acceleration) = dv + u * r;
    P(steering_wheel_angle) = th / DEG;
    P(steer_angle) = delta / DEG;
    P(kingpin_moment) = kingpin;
    P(friction_torque) = -Tf;
    P(drive_force) = Fd;
}

void dv_get_states(const dv_model *m, double *x)
{
    for (int i = 0; i < DV_N_STATES; i++) x[i] = m->v[DV_STATE_VR[i]];
}

void dv_set_states(dv_model *m, const double *x)
{
    for (int i = 0; i < DV_N_STATES; i++) m->v[DV_STATE_VR[i]] = x[i];
}

void dv_get_derivatives(const dv_model *m, double *dx)
{
    for (int i = 0; i < DV_N_STATES; i++) dx[i] = m->v[DV_DER_VR[i]];
}

int dv_check_states(dv_model *m)
{
    for (int i = 0; i < DV_N_STATES; i++) {
        double s = m->v[DV_STATE_VR[i]], d = m->v[DV_DER_VR[i]];
        if (!isfinite(s) || !isfinite(d)) {
            snprintf(m->message, sizeof(m->message),
                     "The state %s (vr %u) became %g at t = %g s: the run diverged "
                     "(try a smaller solver_step)", DV_VARS[DV_STATE_VR[i] - 1].name,
                     DV_STATE_VR[i], isfinite(s) ? d : s, m->time);
            return 1;
        }
    }
    double u = P(longitudinal_velocity);
    if (u < 0.5 || fabs(P(yaw_rate)) > 5.0 || fabs(P(lateral_velocity)) > 20.0
        || fabs(P(steering_wheel_angle_rad)) > 40.0) {
        snprintf(m->message, sizeof(m->message),
                 "The run left the model's range at t = %g s (longitudinal_velocity %g m/s, "
                 "yaw_rate %g rad/s, lateral_velocity %g m/s, steering_wheel_angle %g deg): "
                 "diverged or spun", m->time, u, P(yaw_rate), P(lateral_velocity),
                 P(steering_wheel_angle_rad) / DEG);
        return 1;
    }
    return 0;
}

/* One classical RK4 step of length h from the current states, whose derivatives the caller has
 * evaluated (k0); on return the states are the new ones and every output and der() variable is
 * evaluated there, so the next step reuses them as its k0 (4 evaluations per step, not 5). */
static void rk4_step(dv_model *m, double h)
{
    double x0[DV_N_STATES], k[4][DV_N_STATES], xs[DV_N_STATES];
    dv_get_states(m, x0);
    dv_get_derivatives(m, k[0]);
    for (int i = 0; i < DV_N_STATES; i++) xs[i] = x0[i] + 0.5 * h * k[0][i];
    dv_set_states(m, xs);
    dv_derivatives(m);
    dv_get_derivatives(m, k[1]);
    for (int i = 0; i < DV_N_STATES; i++) xs[i] = x0[i] + 0.5 * h * k[1][i];
    dv_set_states(m, xs);
    dv_derivatives(m);
    dv_get_derivatives(m, k[2]);
    for (int i = 0; i < DV_N_STATES; i++) xs[i] = x0[i] + h * k[2][i];
    dv_set_states(m, xs);
    dv_derivatives(m);
    dv_get_derivatives(m, k[3]);
    for (int i = 0; i < DV_N_STATES; i++)
        xs[i] = x0[i] + h / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
    dv_set_states(m, xs);
    dv_derivatives(m);
}

/* How many equal RK4 pieces a step of length h needs while the steering slides. Two things in
 * the LuGre friction are fast, and only while the steering wheel moves: (1) the bristle state
 * relaxes at the rate s0 |w| / g(w) (500 1/s per rad/s of wheel rate with the defaults; RK4 is
 * unstable beyond 2.8/h and inaccurate well before), and (2) the Stribeck curve and the |w| kink
 * act within ws = steering_stribeck_rate of w = 0, which the wheel crosses at its acceleration
 * dw/dt. The step is cut so that the bristle rate times the piece stays below STIFF_LIMIT and
 * the wheel rate changes by at most STRIBECK_LIMIT * ws per piece. While the wheel sticks (w and
 * dw/dt near zero, the whole of a drift run from straight ahead) this is 1. It depends only on
 * the states, so the result is the same for any communication step that is a multiple of h,
 * and the pieces only ever shorten the step: the solution converges to the same ODE solution
 * as Model Exchange. */
#define STIFF_LIMIT 0.5
#define STRIBECK_LIMIT 0.2
#define MAX_PIECES 256

static long steering_pieces(const dv_model *m, double h)
{
    if (P(steering_locked) != 0.0) return 1;
    double Tc = P(steering_friction), Ts = fmax(P(steering_stiction), Tc);
    if (Ts <= 0.0) return 1;
    double w = P(steering_wheel_rate), ws = P(steering_stribeck_rate);
    double gw = Tc + (Ts - Tc) * exp(-(w / ws) * (w / ws));
    double rate = P(steering_bristle_stiffness) * fabs(w) / gw;
    double need = fmax(rate * h / STIFF_LIMIT,
                       fabs(P(der_steering_wheel_rate)) * h / (STRIBECK_LIMIT * ws));
    if (!(need < (double)MAX_PIECES)) return MAX_PIECES;  /* also NaN: the check reports it */
    long n = (long)ceil(need);
    return n < 1 ? 1 : n;
}

int dv_step(dv_model *m, double dt)
{
    double h_max = P(solver_step);
    long n = (long)ceil(dt / h_max - 1e-9);
    if (n < 1) n = 1;
    double h = dt / (double)n, t0 = m->time;
    dv_derivatives(m);  /* inputs may have changed since the last step */
    for (long s = 0; s < n; s++) {
        long pieces = steering_pieces(m, h);
        double hp = h / (double)pieces;
        for (long j = 0; j < pieces; j++) {
            rk4_step(m, hp);
            m->time = t0 + ((double)s + (double)(j + 1) / (double)pieces) * h;
            if (dv_check_states(m)) return 1;
        }
    }
    m->time = t0 + dt;
    return 0;
}

/* ------------------------------------------------------------------ setting variables */

const dv_var_info *dv_find_var(unsigned vr)
{
    if (vr < 1 || vr > DV_MAX_VR) return NULL;
    const dv_var_info *v = &DV_VARS[vr - 1];
    return v->vr == vr ? v : NULL;
}

int dv_set_value(dv_model *m, unsigned vr, double value, int type, int before_init_end)
{
    const dv_var_info *v = dv_find_var(vr);
    char *msg = m->message;
    size_t n = sizeof(m->message);
    if (!v || v->type != type) {
        snprintf(msg, n, "unknown value reference %u", vr);
        return 1;
    }
    if (v->causality == DV_PARAMETER) {
        if (!before_init_end) {
            snprintf(msg, n, "variable %s (vr %u) is a fixed parameter and cannot be set after "
                     "initialisation", v->name, vr);
            return 1;
        }
    } else if (v->causality != DV_INPUT) {
        snprintf(msg, n, "variable %s (vr %u) is not a parameter or input", v->name, vr);
        return 1;
    }
    if (!isfinite(value)) {
        snprintf(msg, n, "variable %s (vr %u) cannot be set to %g; it must be a finite number "
                 "in [%g, %g]", v->name, vr, value, v->min, v->max);
        return 1;
    }
    if (v->has_max && value > v->max) {
        snprintf(msg, n, "The maximum value for variable %s (vr %u) is %g, requested value is "
                 "%g (allowed range [%g, %g])", v->name, vr, v->max, value, v->min, v->max);
        return 1;
    }
    if (v->has_min && value < v->min) {
        snprintf(msg, n, "The minimum value for variable %s (vr %u) is %g, requested value is "
                 "%g (allowed range [%g, %g])", v->name, vr, v->min, value, v->min, v->max);
        return 1;
    }
    m->v[vr] = value;
    return 0;
}
