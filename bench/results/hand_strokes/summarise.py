import re,sys,statistics
rows={}
name=None
for f in sys.argv[1:] or ['raw_output.txt']:
    for line in open(f):
        m=re.match(r'(\S+) diag (\d+) clean fit ([\d.]+) limit ([\d.]+)',line)
        if m: name=m.group(1); rows[name]={'clean':float(m.group(3)),'limit':float(m.group(4))}; continue
        m=re.match(r'\s+jitter ([\d.]+): admissible (\d)/(\d) sigma\^ (\S+) dist smoothed (\S+) raw (\S+) px(.*)',line)
        if m and name:
            j=float(m.group(1)); rest=m.group(7)
            d={'adm':m.group(2)=='1','sd':float(m.group(5)),'rd':float(m.group(6))}
            f1=re.search(r' fit ([\d.]+) \((\w+)\) (MET|missed)',rest)
            if f1: d['fit']=float(f1.group(1)); d['verdict']=f1.group(2); d['met']=f1.group(3)=='MET'
            f2=re.search(r'raw-fit ([\d.]+) \((\w+)\) (MET|missed)',rest)
            if f2: d['rawfit']=float(f2.group(1)); d['rawverdict']=f2.group(2); d['rawmet']=f2.group(3)=='MET'
            rows[name][j]=d
done=[n for n in rows if all(j in rows[n] and 'fit' in rows[n][j] for j in (0.4,0.8,1.0))]
print(len(done),'shapes complete')
for j in (0.4,0.8,1.0):
    met=sum(rows[n][j]['met'] for n in done); good=sum(rows[n][j]['verdict']=='good' for n in done)
    ratio=[rows[n][j]['sd']/rows[n][j]['rd'] for n in done]
    print(f'jitter {j}: met {met}/{len(done)}, good verdict {good}/{len(done)}, stroke distance smoothed/raw median {statistics.median(ratio):.2f}')
raw=[n for n in done if 'rawfit' in rows[n][0.8]]
print('raw 0.8: met',sum(rows[n][0.8]['rawmet'] for n in raw),'/',len(raw),' good',sum(rows[n][0.8]['rawverdict']=='good' for n in raw))
# margin: fit - limit
for j in (0.8,1.0):
    miss=[(n, rows[n][j]['fit'], rows[n]['limit'], rows[n][j]['sd'], rows[n][j]['rd']) for n in done if not rows[n][j]['met']]
    print(j,'missed:',' '.join(f"{n}({a:.4f}>{b:.4f})" for n,a,b,c,d in miss))
