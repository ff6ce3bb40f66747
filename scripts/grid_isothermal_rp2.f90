! Riemann solvers for the 2D isothermal Euler equations in Clawpack's wave-propagation
! form, for scripts/grid_reference.py (PyClaw's classic 2D solver calls them).
!
!   q = (rho, rho u, rho v),   f(q) = (rho u, rho u^2 + c^2 rho, rho u v)
!
! with the constant sound speed c (common block cparam, set from Python). Clawpack 5.14
! ships no isothermal solver, so these are project code, tested against the project's
! exact isothermal Riemann solver (scripts/grid_reference.py --tubes).
!
! rpn2: Roe's linearisation (Roe 1981; LeVeque 2002, sec. 15.3, with the isothermal
! pressure c^2 rho): Roe-averaged velocities u~ = (sqrt(rho_l) u_l + sqrt(rho_r) u_r)
! / (sqrt(rho_l) + sqrt(rho_r)) and the same for v; waves of speeds u~ - c, u~, u~ + c.
! Transonic rarefactions get the Harten-Hyman entropy fix (LeVeque 2002, sec. 15.3.6).
! Where the Roe intermediate density is not positive (near vacuum), the interface
! falls back to the HLLE solver (Einfeldt 1988: signal speeds min(u_l - c, u~ - c) and
! max(u_r + c, u~ + c)), which keeps the density positive; counters%fallbacks counts them.
!
! rpt2: splits a normal fluctuation into up- and down-going parts with the transverse
! eigenvectors of the same Roe state.

module counters
    implicit none
    integer :: fallbacks = 0
end module counters

subroutine rpn2(ixy, maxm, meqn, mwaves, maux, mbc, mx, ql, qr, auxl, auxr, wave, s, amdq, apdq)
    use counters, only: fallbacks
    implicit none
    integer, intent(in) :: ixy, maxm, meqn, mwaves, maux, mbc, mx
    double precision, intent(in) :: ql(meqn, 1-mbc:maxm+mbc), qr(meqn, 1-mbc:maxm+mbc)
    double precision, intent(in) :: auxl(maux, 1-mbc:maxm+mbc), auxr(maux, 1-mbc:maxm+mbc)
    double precision, intent(out) :: wave(meqn, mwaves, 1-mbc:maxm+mbc), s(mwaves, 1-mbc:maxm+mbc)
    double precision, intent(out) :: amdq(meqn, 1-mbc:maxm+mbc), apdq(meqn, 1-mbc:maxm+mbc)
    double precision :: c
    common /cparam/ c
    integer :: i, mu, mv, k
    double precision :: rl, rr, ul, ur, vl, vr, sl, sr, u, v, d(3), a1, a2, a3
    double precision :: left_speed, right_speed, star_speed, beta, fl(3), fr(3), qhll(3), qleft(3), qright(3)

    if (ixy == 1) then
        mu = 2
        mv = 3
    else
        mu = 3
        mv = 2
    end if
    do i = 2-mbc, mx+mbc
        rl = qr(1, i-1)
        rr = ql(1, i)
        ul = qr(mu, i-1) / rl
        ur = ql(mu, i) / rr
        vl = qr(mv, i-1) / rl
        vr = ql(mv, i) / rr
        sl = sqrt(rl)
        sr = sqrt(rr)
        u = (sl * ul + sr * ur) / (sl + sr)
        v = (sl * vl + sr * vr) / (sl + sr)
        d(1) = rr - rl
        d(2) = ql(mu, i) - qr(mu, i-1)
        d(3) = ql(mv, i) - qr(mv, i-1)
        a1 = ((u + c) * d(1) - d(2)) / (2.d0 * c)
        a3 = (d(2) - (u - c) * d(1)) / (2.d0 * c)
        a2 = d(3) - v * d(1)
        wave(:, :, i) = 0.d0
        amdq(:, i) = 0.d0
        apdq(:, i) = 0.d0
        if (rl + a1 > 0.d0 .and. rr - a3 > 0.d0) then
            wave(1, 1, i) = a1
            wave(mu, 1, i) = a1 * (u - c)
            wave(mv, 1, i) = a1 * v
            s(1, i) = u - c
            wave(mv, 2, i) = a2
            s(2, i) = u
            wave(1, 3, i) = a3
            wave(mu, 3, i) = a3 * (u + c)
            wave(mv, 3, i) = a3 * v
            s(3, i) = u + c
            do k = 1, 3
                amdq(:, i) = amdq(:, i) + min(s(k, i), 0.d0) * wave(:, k, i)
                apdq(:, i) = apdq(:, i) + max(s(k, i), 0.d0) * wave(:, k, i)
            end do
            ! Harten-Hyman: a transonic 1-rarefaction (u_l - c < 0 < u_* - c) or
            ! 3-rarefaction (u_** + c < 0 < u_r + c) is split between its edge speeds.
            left_speed = ul - c
            star_speed = (qr(mu, i-1) + wave(mu, 1, i)) / (rl + a1) - c
            if (left_speed < 0.d0 .and. star_speed > 0.d0) then
                beta = (star_speed - s(1, i)) / (star_speed - left_speed)
                amdq(:, i) = amdq(:, i) - min(s(1, i), 0.d0) * wave(:, 1, i) + beta * left_speed * wave(:, 1, i)
                apdq(:, i) = apdq(:, i) - max(s(1, i), 0.d0) * wave(:, 1, i) &
                    + (1.d0 - beta) * star_speed * wave(:, 1, i)
            end if
            right_speed = ur + c
            star_speed = (ql(mu, i) - wave(mu, 3, i)) / (rr - a3) + c
            if (star_speed < 0.d0 .and. right_speed > 0.d0) then
                beta = (right_speed - s(3, i)) / (right_speed - star_speed)
                amdq(:, i) = amdq(:, i) - min(s(3, i), 0.d0) * wave(:, 3, i) + beta * star_speed * wave(:, 3, i)
                apdq(:, i) = apdq(:, i) - max(s(3, i), 0.d0) * wave(:, 3, i) &
                    + (1.d0 - beta) * right_speed * wave(:, 3, i)
            end if
        else
            fallbacks = fallbacks + 1
            qleft = (/ rl, rl * ul, rl * vl /)
            qright = (/ rr, rr * ur, rr * vr /)
            fl = (/ rl * ul, rl * ul * ul + c * c * rl, rl * ul * vl /)
            fr = (/ rr * ur, rr * ur * ur + c * c * rr, rr * ur * vr /)
            left_speed = min(ul - c, u - c)
            right_speed = max(ur + c, u + c)
            qhll = (right_speed * qright - left_speed * qleft - (fr - fl)) / (right_speed - left_speed)
            wave(1, 1, i) = qhll(1) - qleft(1)
            wave(mu, 1, i) = qhll(2) - qleft(2)
            wave(mv, 1, i) = qhll(3) - qleft(3)
            s(1, i) = left_speed
            s(2, i) = 0.5d0 * (left_speed + right_speed)
            wave(1, 3, i) = qright(1) - qhll(1)
            wave(mu, 3, i) = qright(2) - qhll(2)
            wave(mv, 3, i) = qright(3) - qhll(3)
            s(3, i) = right_speed
            do k = 1, 3, 2
                amdq(:, i) = amdq(:, i) + min(s(k, i), 0.d0) * wave(:, k, i)
                apdq(:, i) = apdq(:, i) + max(s(k, i), 0.d0) * wave(:, k, i)
            end do
        end if
    end do
end subroutine rpn2

subroutine rpt2(ixy, imp, maxm, meqn, mwaves, maux, mbc, mx, ql, qr, aux1, aux2, aux3, asdq, bmasdq, bpasdq)
    implicit none
    integer, intent(in) :: ixy, imp, maxm, meqn, mwaves, maux, mbc, mx
    double precision, intent(in) :: ql(meqn, 1-mbc:maxm+mbc), qr(meqn, 1-mbc:maxm+mbc)
    double precision, intent(in) :: aux1(maux, 1-mbc:maxm+mbc), aux2(maux, 1-mbc:maxm+mbc)
    double precision, intent(in) :: aux3(maux, 1-mbc:maxm+mbc), asdq(meqn, 1-mbc:maxm+mbc)
    double precision, intent(out) :: bmasdq(meqn, 1-mbc:maxm+mbc), bpasdq(meqn, 1-mbc:maxm+mbc)
    double precision :: c
    common /cparam/ c
    integer :: i, mu, mv, k
    double precision :: rl, rr, sl, sr, u, v, b(3), w(3, 3), sb(3)

    if (ixy == 1) then
        mu = 2
        mv = 3
    else
        mu = 3
        mv = 2
    end if
    do i = 2-mbc, mx+mbc
        rl = qr(1, i-1)
        rr = ql(1, i)
        sl = sqrt(rl)
        sr = sqrt(rr)
        u = (qr(mu, i-1) / sl + ql(mu, i) / sr) / (sl + sr)
        v = (qr(mv, i-1) / sl + ql(mv, i) / sr) / (sl + sr)
        b(1) = ((v + c) * asdq(1, i) - asdq(mv, i)) / (2.d0 * c)
        b(2) = asdq(mu, i) - u * asdq(1, i)
        b(3) = (asdq(mv, i) - (v - c) * asdq(1, i)) / (2.d0 * c)
        w = 0.d0
        w(1, 1) = b(1)
        w(mu, 1) = b(1) * u
        w(mv, 1) = b(1) * (v - c)
        sb(1) = v - c
        w(mu, 2) = b(2)
        sb(2) = v
        w(1, 3) = b(3)
        w(mu, 3) = b(3) * u
        w(mv, 3) = b(3) * (v + c)
        sb(3) = v + c
        bmasdq(:, i) = 0.d0
        bpasdq(:, i) = 0.d0
        do k = 1, 3
            bmasdq(:, i) = bmasdq(:, i) + min(sb(k), 0.d0) * w(:, k)
            bpasdq(:, i) = bpasdq(:, i) + max(sb(k), 0.d0) * w(:, k)
        end do
    end do
end subroutine rpt2
