#!/usr/bin/env python3
# Pressure noise along the ramp's slope (rms of p - kernel-weighted mean p of the fluid around,
# over fluid particles within 2h of the slope) and max |rho/rho0 - 1|, from the snapshots of
# /tmp/ramp_mirror and /tmp/ramp_dummy (docs/reports/validation.md, the ramp; dx = 0.012, h = 1.5 dx).
import csv, math, sys
dx=0.012; h=1.5*dx; R=2*h; aD=7/(4*math.pi*h*h)
def W(r):
    q=r/h
    return aD*(1-q/2)**4*(2*q+1) if q<2 else 0.0
L=math.hypot(0.224,0.06); nx,ny=0.06/L,0.224/L
for m in ['mirror','dummy']:
    out=[]
    for t in ['1.090','1.290','1.600','2.000']:
        with open(f'/tmp/ramp_{m}/snapshot_t{t}.csv') as f:
            rd=csv.DictReader(l for l in f if not l.startswith('#'))
            rows=[tuple(float(r[k]) for k in ('x','y','vx','vy','rho','p')) for r in rd]
        s2=0;n=0;dmax=max(abs(r[4]/1000-1) for r in rows)
        for (x,y,vx,vy,rho,p) in rows:
            ex,ey=x-0.6,y-0.06; d=ex*nx+ey*ny; s=ex*ny-ey*nx
            if not (d<R and 0<=s<=L): continue
            pw=w=0
            for (x2,y2,_,_,_,p2) in rows:
                if abs(x2-x)<R and abs(y2-y)<R:
                    ww=W(math.hypot(x-x2,y-y2)); pw+=p2*ww; w+=ww
            s2+=(p-pw/w)**2; n+=1
        out.append(f"t={t}: noise {math.sqrt(s2/n):.0f} Pa (n={n}), max|rho/rho0-1| {dmax:.4f}")
    print(m, '; '.join(out))
