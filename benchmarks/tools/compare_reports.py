import json,sys,os
A,B=sys.argv[1],sys.argv[2]
bad=0
for root,_,files in os.walk(A):
    for fn in files:
        if fn!='report.json': continue
        pa=os.path.join(root,fn); pb=pa.replace(A,B,1)
        a=json.load(open(pa)); b=json.load(open(pb))
        def walk(x,y,p=''):
            global bad
            if isinstance(x,dict):
                if list(x.keys())!=list(y.keys()): print(pa,p,'KEYS', [k for k in x if k not in y], [k for k in y if k not in x]); bad+=1
                for k in x:
                    if k in y: walk(x[k],y[k],p+'/'+k)
            elif isinstance(x,list):
                if len(x)!=len(y): print(pa,p,'len',len(x),len(y)); bad+=1; return
                for i,(u,v) in enumerate(zip(x,y)): walk(u,v,p+'/%d'%i)
            elif x!=y and not ('time' in p or p.endswith('_s') or 'wall' in p):
                print(pa,p,x,y); bad+=1
        walk(a,b)
print('differences:',bad)
