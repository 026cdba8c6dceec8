import numpy as np
from scipy.optimize import least_squares
# design in theta = 2*pi*f/fs; sections (x+a)/(x+b), x = 1 - w, w = z^-1
r = 10**0.5
NT = 8   # free top sections
NL = 40  # lattice below
def build(params):
    la, lb = params[:NT], params[NT:2*NT]
    a = list(np.exp(la)); b = list(np.exp(lb))
    # lattice continues below the lowest free section
    amin, bmin = np.exp(la[-1]), np.exp(lb[-1])
    for j in range(1, NL+1):
        a.append(amin*r**-j); b.append(bmin*r**-j)
    return np.array(a), np.array(b)
def logH2(a,b,th):
    x = 1-np.exp(-1j*th)
    out = np.zeros_like(th)
    for ai,bi in zip(a,b):
        out += np.log(np.abs((x+ai)/(x+bi))**2)
    return out
th = np.pi*np.logspace(-7, 0, 3000)
tgt = -np.log(2*np.sin(th/2))  # pink
def res(p):
    a,b = build(p[:-1])
    return (logH2(a,b,th)-tgt-p[-1])*10/np.log(10)
# initial: pinks poles b below zeros a by r^(1/2)
top = np.pi   # start lattice near nyquist
b0 = top*r**-np.arange(NT)*0.5; a0 = b0*r**0.5
p0 = np.concatenate([np.log(a0), np.log(b0), [0.0]])
s = least_squares(res, p0, xtol=1e-14, ftol=1e-14, gtol=1e-14)
print("max dev dB", np.abs(res(s.x)).max(), "gain", s.x[-1])
a,b = build(s.x[:-1])
print("a", a[:NT]); print("b", b[:NT])
# ratios in lattice check
print("ratio a/b top", a[:NT]/b[:NT])
print("lattice ratio", a[NT-1]/a[NT-2], b[NT-1]/b[NT-2])
np.save('/tmp/pinkfit.npy', s.x)
# parallel form for f_lo = 1e-4 at fs=100: keep sections with b >= 2pi*1e-6
keep = b >= 2*np.pi*1e-6
aa, bb = a[keep], b[keep]
K=len(aa)
# H(w) = prod (1+a - w)/(1+b - w) = prod (1+a)/(1+b) * (1 - w/(1+a))/(1 - w/(1+b))
p = 1/(1+bb); z = 1/(1+aa); g = np.prod((1+aa)/(1+bb))
d = g*np.prod(z)/np.prod(p)
res_ = np.array([g*np.prod(1-z/pi)/np.prod([1-pj/pi for pj in p if pj!=pi]) for pi in p])
print("K", K, "d", d, "residues", res_)
P = 1/(1-np.outer(p,p))
print("cond P", np.linalg.cond(P), "eig", np.sort(np.linalg.eigvalsh(P))[:5])
