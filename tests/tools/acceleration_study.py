"""The thermal acceleration and continuation against the unaccelerated run
on tests/data/small_sliding.toml (docs/speed-accuracy.md).

Usage: acceleration_study.py GRIT_BINARY REPO_ROOT   (run in a scratch folder;
needs numpy and netCDF4, as in the test venv)
"""
import subprocess, json, sys, numpy as np, netCDF4 as nc, time
G = sys.argv[1]
base = open(sys.argv[2] + '/tests/data/small_sliding.toml').read()
def scene(extra, steps, every):
    t=base.replace('monitor = ["lower", "upper"]\n','monitor = ["lower", "upper"]\n'+extra+'\n')
    t=t.replace('steps = 6000','steps = %d'%steps).replace('every = 1000','every = %d'%every)
    return t
def run(name, text):
    open(name+'.toml','w').write(text)
    t0=time.time()
    subprocess.run([G,'run',name+'.toml','--out',name+'.nc','--summary',name+'.json','--threads','1'],check=True,capture_output=True)
    wall=time.time()-t0
    d=nc.Dataset(name+'.nc'); s=json.load(open(name+'.json'))
    T=d['temperature'][-1]; x=d['coordinates'][-1]; typ=d['type'][-1]; grp=d['group'][-1]
    z=x[:,2]
    steel=(typ==1)
    lower=steel&(z<0.004); upper=steel&(z>0.004)
    zl=z[lower].max(); zu=z[upper].min()
    sl=lower&(z>zl-0.0004); su=upper&(z<zu+0.0004)
    return dict(Tl=float(T[sl].mean()), Tu=float(T[su].mean()), Tmax=float(T.max()), s=s, wall=wall, d=d)
def rates(r):
    # reservoir heat rate over the last 10 % of the run (J/m per s)
    d=r['d']; t=d['time'][:]; q=d['reservoir_heat'][:]
    k=int(0.9*(len(t)-1))
    rate=(q[-1]-q[k])/(t[-1]-t[k]); return rate
ref=run('ref', scene('', 120000, 1000))
rr=rates(ref); share_ref=rr[0]/rr.sum()
print('ref', ref['Tl'], ref['Tu'], 'share', share_ref, 'wall', ref['wall'], ref['s']['time'])
for m in [3,10,30,100]:
    r=run('m%d'%m, scene("acceleration = %g"%m, 120000//m, max(10,(1000//m)//10*10)))
    q=rates(r); sh=q[0]/q.sum()
    print('m',m, 'Tl %.3f (%.2f K) Tu %.3f (%.2f K) share %.4f (%.4f) wall %.2f steps %d'%(r['Tl'],r['Tl']-ref['Tl'],r['Tu'],r['Tu']-ref['Tu'],sh,sh-share_ref,r['wall'],r['s']['steps']))
for w in [1e-4,2e-4,5e-4,1e-3,2e-3]:
    r=run('w%g'%w, scene('continuation_window = %g\ncontinuation_tolerance = 0.05'%w, 120000, 1000))
    c=r['s']['thermal']['continuation']; sol=c.get('solution')
    if sol:
        q=np.array([sol['reservoir_heat_rate']['lower_wall'],sol['reservoir_heat_rate']['upper_wall']]); sh=q[0]/q.sum()
    else: sh=float('nan')
    print('W',w,'steady',c['steady'],'steps',r['s']['steps'],'Tl %.3f (%.2f K) Tu %.3f (%.2f K) share %.4f (%.4f) wall %.2f'%(r['Tl'],r['Tl']-ref['Tl'],r['Tu'],r['Tu']-ref['Tu'],sh,sh-share_ref,r['wall']))
