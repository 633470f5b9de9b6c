"""The elastic backfill of crates/scenarios/tests/walls.rs with its faces bonded: a check of
direction for the rough-wall thrust in docs/retaining-walls.md, independent of talus.

A 8 m x 4 m plane-strain elastic block (E = 10 MPa, nu = 0.25, rho = 2000 kg/m3, g = 10
m/s2) on linear triangles, between a wall at x = 0 and a smooth boundary at x = 8, on a base
at y = 0. Prints the wall's normal force over K0 rho g H^2/2 (K0 = nu/(1 - nu)), without the
corner node, whose reaction is shared with the base, for: a smooth wall on a smooth base, a
bonded wall on a smooth base, and a bonded wall on a bonded base. Bonded means no slip and
no separation, stiffer than the rough law (|q| <= 10 p, p >= 0).

Run with: python3 docs/scripts/bonded-backfill.py 64   (needs numpy; 64 cells along x)
Measured: -0.969, -0.806, -0.398 at 64 (the sign is the reaction's: the wall pushes on the
block); with the corner node, 0.85 and 0.41 for the bonded wall.
"""
import numpy as np, sys
E,nu,rho,g=1e7,0.25,2000.,10.
L,H=8.,4.
nx,ny=int(sys.argv[1]),int(sys.argv[1])//2
xs=np.linspace(0,L,nx+1); ys=np.linspace(0,H,ny+1)
X,Y=np.meshgrid(xs,ys,indexing='ij'); P=np.c_[X.ravel(),Y.ravel()]
idx=lambda i,j:i*(ny+1)+j
tris=[]
for i in range(nx):
  for j in range(ny):
    a,b,c,d=idx(i,j),idx(i+1,j),idx(i+1,j+1),idx(i,j+1)
    tris+= [(a,b,c),(a,c,d)] if (i+j)%2==0 else [(a,b,d),(b,c,d)]
lam=E*nu/((1+nu)*(1-2*nu)); mu=E/(2*(1+nu))
D=np.array([[lam+2*mu,lam,0],[lam,lam+2*mu,0],[0,0,mu]])
n=len(P); K=np.zeros((2*n,2*n)); f=np.zeros(2*n)
for t in tris:
  x=P[list(t)]; A=0.5*((x[1,0]-x[0,0])*(x[2,1]-x[0,1])-(x[2,0]-x[0,0])*(x[1,1]-x[0,1]))
  b=np.array([x[1,1]-x[2,1],x[2,1]-x[0,1],x[0,1]-x[1,1]])/(2*A)
  c=np.array([x[2,0]-x[1,0],x[0,0]-x[2,0],x[1,0]-x[0,0]])/(2*A)
  B=np.zeros((3,6))
  for k in range(3):
    B[0,2*k]=b[k];B[1,2*k+1]=c[k];B[2,2*k]=c[k];B[2,2*k+1]=b[k]
  ke=A*B.T@D@B; dofs=np.array([[2*v,2*v+1] for v in t]).ravel()
  K[np.ix_(dofs,dofs)]+=ke
  for v in t: f[2*v+1]-=rho*g*A/3
def solve(wall_rough,base_rough):
  fixed=set()
  for i in range(nx+1):
    for j in range(ny+1):
      v=idx(i,j); x,y=P[v]
      if x==0: fixed.add(2*v); 
      if x==0 and wall_rough: fixed.add(2*v+1)
      if x==L: fixed.add(2*v)
      if y==0: fixed.add(2*v+1)
      if y==0 and base_rough and x<L: fixed.add(2*v)
  fr=np.array(sorted(set(range(2*n))-fixed))
  u=np.zeros(2*n); u[fr]=np.linalg.solve(K[np.ix_(fr,fr)],f[fr])
  R=K@u-f
  wall=[idx(0,j) for j in range(1,ny+1)]
  c0=idx(0,0); print('  corner reaction', -R[2*c0]/k0, R[2*c0+1])
  N=sum(-R[2*v] for v in wall) # reaction pushing +x into body => R_x positive on body... 
  T=sum(R[2*v+1] for v in wall)
  return N,T
k0=nu/(1-nu)*rho*g*H*H/2
for wr,br in [(0,0),(1,0),(1,1)]:
  N,T=solve(wr,br); print(f"wall rough {wr} base rough {br}: N/K0thrust={N/k0:.4f}  T={T:.1f}")
