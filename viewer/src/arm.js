// The arm's link chain from its DH table, as the simulator's arm::DhChain computes it
// (models/arm/table_guard.cc). The table, the mounting base and the racket's place in the
// flange frame come from the report's JSON (data.arm, written by apps/report.cc from
// models/arm/wam7w.pbtxt): this file holds no kinematic numbers of its own.
//
// Frames: X_W0 = base rotation (quaternion w, x, y, z) with the shoulder at R (0, 0,
// base_to_shoulder_m); X_{i-1,i} = Rz(q_i + offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i); the flange
// is frame 7, the racket centre X_W7 * center_in_flange_m and its normal R_W7 * normal_in_flange.
// Poses are [R (3x3, row-major, 9 numbers), p (3)] in doubles.

function quatToR([w, x, y, z]) {
  return [
    1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
    2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
    2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y),
  ];
}

function mulRR(A, B) {
  const C = new Array(9);
  for (let i = 0; i < 3; ++i) {
    for (let j = 0; j < 3; ++j) C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
  }
  return C;
}

function mulRv(A, v) {
  return [A[0] * v[0] + A[1] * v[1] + A[2] * v[2], A[3] * v[0] + A[4] * v[1] + A[5] * v[2],
    A[6] * v[0] + A[7] * v[1] + A[8] * v[2]];
}

/// The chain of one arm description (data.arm). frames(q) -> 8 poses {R, p}: frame 0 (the
/// shoulder) and links 1..7 in the world frame.
export class ArmChain {
  constructor(arm) {
    if (!arm || !Array.isArray(arm.dh) || arm.dh.length !== 7) {
      throw new Error('report data: "arm" must hold a 7-joint DH table');
    }
    this.arm = arm;
    const R0 = quatToR(arm.base_q_wxyz);
    this.X0 = { R: R0, p: mulRv(R0, [0, 0, arm.base_to_shoulder_m]) };
    this.joints = arm.dh.map((j) => ({ a: j.a_m, d: j.d_m, ca: Math.cos(j.alpha_rad), sa: Math.sin(j.alpha_rad), off: j.theta_offset_rad }));
  }

  frames(q) {
    const X = [this.X0];
    for (let i = 0; i < 7; ++i) {
      const { a, d, ca, sa, off } = this.joints[i];
      const th = q[i] + off, ct = Math.cos(th), st = Math.sin(th);
      const R = [ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0, sa, ca];
      const prev = X[i];
      const pl = mulRv(prev.R, [a * ct, a * st, d]);
      X.push({ R: mulRR(prev.R, R), p: [prev.p[0] + pl[0], prev.p[1] + pl[1], prev.p[2] + pl[2]] });
    }
    return X;
  }

  /// What the page draws for joint angles q: the points of the chain, from the mounting base
  /// (world origin) through the shoulder and the link frames to the racket centre, and the
  /// racket's centre and normal.
  pose(q) {
    const X = this.frames(q);
    const r = this.arm.racket;
    const X7 = X[7];
    const c = mulRv(X7.R, r.center_in_flange_m);
    const centre = [X7.p[0] + c[0], X7.p[1] + c[1], X7.p[2] + c[2]];
    const normal = mulRv(X7.R, r.normal_in_flange);
    return { points: [[0, 0, 0], ...X.map((f) => f.p), centre], centre, normal };
  }
}
