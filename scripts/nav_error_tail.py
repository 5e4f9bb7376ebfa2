#!/usr/bin/env python3
# Usage: scripts/nav_error_tail.py OUT_DIR   (a compare output folder: montecarlo.json,
# lincov.json and the sample store store.h5, read with h5py)
# Share of samples whose relative-position navigation error lies outside LinCov's 3σ ellipsoid
# (Mahalanobis d² > χ²₃(0.9973) = 14.16), per key time, and the σ of the samples inside d² < 40.
import json, sys, math
import h5py
def inv3(m):
    a,b,c=m[0];d,e,f=m[1];g,h,i=m[2]
    A=e*i-f*h;B=-(d*i-f*g);C=d*h-e*g;det=a*A+b*B+c*C
    return [[A/det,-(b*i-c*h)/det,(b*f-c*e)/det],[B/det,(a*i-c*g)/det,-(a*f-c*d)/det],[C/det,-(a*h-b*g)/det,(a*e-b*d)/det]]
def sd(xs):
    n=len(xs);m=sum(xs)/n;return math.sqrt(sum((x-m)**2 for x in xs)/(n-1))
d = sys.argv[1]
mc = json.load(open(d + '/montecarlo.json')); lc = json.load(open(d + '/lincov.json'))
names = [k['name'] for k in mc['key_times']]
for key in ['transfer-', 'midcourse-', 'arrival-', 'end']:
    k = names.index(key)
    P = [r[0:3] for r in lc['key_times'][k]['report_P_true']['cov'][0:3]]
    Pi = inv3(P)
    with h5py.File(d + '/store.h5', 'r') as store:
        E = [list(row[0:3]) for row in store['key/report_de'][:, k, :]]
    d2 = [sum(e[i]*Pi[i][j]*e[j] for i in range(3) for j in range(3)) for e in E]
    n = len(d2); out = sum(1 for x in d2 if x > 14.16)
    inl = [e for e, x in zip(E, d2) if x < 40]
    f = lambda v: '/'.join('%.3g' % x for x in v)
    print('%-11s N %d: outside LinCov 3σ ellipsoid %d (%.1f %%; expected 0.27 %%); σ LinCov %s, MC all %s, MC of the %d with d² < 40 %s' % (
        key, n, out, 100.0*out/n, f([math.sqrt(P[i][i]) for i in range(3)]), f([sd([e[i] for e in E]) for i in range(3)]), len(inl), f([sd([e[i] for e in inl]) for i in range(3)])))
