#!/usr/bin/env python3
"""The crate's module dependency graph from its `crate::`/`super::` paths
(comments skipped), and its cycles.

  scripts/module-graph.py          cycles between files (modules)
  scripts/module-graph.py -v       every module's imports, then the cycles
  scripts/module-graph.py --top    the same over the top-level modules
"""
import os,re,sys
root=os.path.join(os.path.dirname(os.path.abspath(__file__)),'..','src')
edges={}
def modname(p):
    rel=os.path.relpath(p,root)[:-3]
    if rel.endswith('/mod'): rel=rel[:-4]
    return rel.replace('/','::')
files={}
for dp,dn,fn in os.walk(root):
    for f in fn:
        if f.endswith('.rs'):
            p=os.path.join(dp,f); files[modname(p)]='\n'.join(l.split('//')[0] for l in open(p).read().splitlines())
names=set(files)
def resolve(path):
    parts=path.split('::')
    while parts:
        c='::'.join(parts)
        if c in names: return c
        parts=parts[:-1]
    return None
for m,s in files.items():
    e=set()
    for u in re.findall(r'crate::((?:\w+::)*\w+)',s):
        r=resolve(u)
        if r and r!=m and not m.startswith(r+'::') and not r.startswith(m+'::'): e.add(r)
    parent='::'.join(m.split('::')[:-1])
    for u in re.findall(r'super::((?:\w+::)*\w+)',s):
        base=parent if not m in ('lib','main') else ''
        r=resolve((base+'::'+u) if base else u)
        if r and r!=m and not m.startswith(r+'::') and not r.startswith(m+'::'): e.add(r)
    edges[m]=e
# SCC
idx={};low={};st=[];on=set();sccs=[];c=[0]
import sys; sys.setrecursionlimit(10000)
def sc(v):
    idx[v]=low[v]=c[0];c[0]+=1;st.append(v);on.add(v)
    for w in edges.get(v,()):
        if w not in edges: continue
        if w not in idx: sc(w);low[v]=min(low[v],low[w])
        elif w in on: low[v]=min(low[v],idx[w])
    if low[v]==idx[v]:
        comp=[]
        while True:
            w=st.pop();on.discard(w);comp.append(w)
            if w==v:break
        if len(comp)>1: sccs.append(sorted(comp))
for v in edges:
    if v not in idx: sc(v)
if '-v' in sys.argv or '--top' in sys.argv:
    top={}
    for k,v in edges.items():
        a=k.split('::')[0]
        top.setdefault(a,set()).update(x.split('::')[0] for x in v if x.split('::')[0]!=a)
if '--top' in sys.argv:
    for k in sorted(top): print(k,'->',', '.join(sorted(top[k])))
    edges=top; idx.clear(); low.clear(); sccs.clear()
    for v in edges:
        if v not in idx: sc(v)
if '-v' in sys.argv:
    for k in sorted(edges): print(k,'->',', '.join(sorted(edges[k])))
print('cycles (strongly connected groups of modules):')
for s in sccs: print('  ',' <-> '.join(s))
