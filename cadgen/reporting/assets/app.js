(function(){
"use strict";
function J(id){return JSON.parse(document.getElementById(id).textContent);}
var D=J("cadgen-data"),G=D.geo,N=D.frames;
var NS="http://www.w3.org/2000/svg";
var svg=document.getElementById("mech");
function $(id){return document.getElementById(id);}
function el(tag,attrs,parent){var e=document.createElementNS(NS,tag);for(var k in attrs)e.setAttribute(k,attrs[k]);if(parent)parent.appendChild(e);return e;}
function show(e,on){e.style.display=on?"":"none";}
function bytes(b64){var s=atob(b64),u=new Uint8Array(s.length);for(var i=0;i<s.length;i++)u[i]=s.charCodeAt(i);return u.buffer;}
// one planar motion (x, y, angle) per body, float32; a body that does not move has one pose
var BD=D.bodies.map(function(b){return {n:b.n,a:new Float32Array(bytes(b.xya))};});
function bodyPose(k,i){var b=BD[k],o=3*(b.n===1?0:i),x=b.a[o];return isFinite(x)?[x,b.a[o+1],b.a[o+2]]:null;}
var view=D.view.slice(),home=D.view.slice();
function setView(){svg.setAttribute("viewBox",view[0]+" "+(-(view[1]+view[3]))+" "+view[2]+" "+view[3]);}
setView();
// static: part shapes, path, zone
var partEls={};
D.parts2d.slice().sort(function(a,b){return a.z-b.z;}).forEach(function(p){
  var g=el("g",{"class":"pg","data-part":p.name},$("g-parts"));
  var col="rgb("+p.colour.map(function(c){return Math.round(c*255);}).join(",")+")";
  function ring(pts){return "M"+pts.map(function(q){return q.join(",");}).join("L")+"Z";}
  // gears: the toothed outline (the ring's teeth line a hole in its flange), the pitch circle dashed
  if(p.outline){el("path",{"class":"part "+p.role+(p.gear?" gear":""),d:ring(p.outline)+(p.inner?ring(p.inner):""),
    "fill-rule":"evenodd",fill:col},g);}
  (p.circles||[]).forEach(function(c){el("circle",{"class":p.gear?"pitch":"part "+p.role,cx:c[0],cy:c[1],r:c[2],fill:p.gear?"none":col},g);});
  if(p.gear==="planet"){var c=p.circles[0];el("line",{"class":"pitch",x1:0,y1:0,x2:c[2],y2:0},g);}
  (p.holes||[]).forEach(function(h){el("circle",{"class":"hole",cx:h[0],cy:h[1],r:h[2]},g);});
  partEls[p.name]=g;
});
function poly(pts){return pts.filter(function(q){return q;}).map(function(q){return q.join(",");}).join(" ");}
$("path-all").setAttribute("points",poly(D.path_all));
$("path-work").setAttribute("points",poly(D.path_work));
var Z=D.zone;
function zline(id,off){var nx=Z.normal[0],ny=Z.normal[1],dx=Z.direction[0],dy=Z.direction[1];
  var s0=Z.start[0]*dx+Z.start[1]*dy,s1=Z.end[0]*dx+Z.end[1]*dy;
  var e=$(id);e.setAttribute("x1",nx*off+dx*s0);e.setAttribute("y1",ny*off+dy*s0);e.setAttribute("x2",nx*off+dx*s1);e.setAttribute("y2",ny*off+dy*s1);}
zline("zone-lo",Z.offset_low);zline("zone-hi",Z.offset_high);
var jointEls={};
Object.keys(G.joints).forEach(function(k){jointEls[k]=el("circle",{"class":"joint",r:1},$("g-joints"));});
var hasQ=!!G.Q;
// helpers
function big(){return 40*Math.hypot(home[2],home[3])+40*Math.hypot(view[2],view[3]);}
function lineThrough(id,p,d){var e=$(id);if(!e)return;if(!p||!d||!isFinite(d[0])){show(e,false);return;}
  var n=Math.hypot(d[0],d[1]);if(!(n>0)){show(e,false);return;}var L=big()/n;show(e,true);
  e.setAttribute("x1",p[0]-L*d[0]);e.setAttribute("y1",p[1]-L*d[1]);e.setAttribute("x2",p[0]+L*d[0]);e.setAttribute("y2",p[1]+L*d[1]);}
function lineAB(id,a,b){lineThrough(id,a,(a&&b)?[b[0]-a[0],b[1]-a[1]]:null);}
function circle(id,c,r){var e=$(id);if(!c||r===null||!isFinite(r)||r<=0){show(e,false);return;}show(e,true);
  e.setAttribute("cx",c[0]);e.setAttribute("cy",c[1]);e.setAttribute("r",r);}
// pole marks and their labels: a mark off the visible drawing is shown at its edge as an
// arrow head pointing to it, its label giving the coordinates; labels are placed greedily
var LB=[];
function mark(k,p){var m=$("m-"+k);if(!m)return;var u=view[2]/110;
  if(!p){show(m,false);m.removeAttribute("data-x");m.removeAttribute("data-y");LB.push({k:k,p:null});return;}
  show(m,true);m.setAttribute("cx",p[0]);m.setAttribute("cy",p[1]);m.setAttribute("r",u*0.75);
  m.setAttribute("data-x",p[0]);m.setAttribute("data-y",p[1]);LB.push({k:k,p:p,pole:true});}
function visRect(){var r=svg.getBoundingClientRect();
  if(!(r.width>0&&r.height>0))return {x:view[0],y:view[1],w:view[2],h:view[3],s:1};
  var s=Math.max(view[2]/r.width,view[3]/r.height),w=r.width*s,h=r.height*s;
  return {x:view[0]+view[2]/2-w/2,y:view[1]+view[3]/2-h/2,w:w,h:h,s:s};}
function ovl(a,b){var w=Math.min(a[0]+a[2],b[0]+b[2])-Math.max(a[0],b[0]),h=Math.min(a[1]+a[3],b[1]+b[3])-Math.max(a[1],b[1]);
  return (w>0&&h>0)?w*h:0;}
// candidate label boxes around an anchor (ax, ay) for a w x h label, nearest first: right of,
// left of or centred on the point, above, below or level with it, then stacked farther up and
// down one label height at a time
function candidates(ax,ay,w,h,g){var c=[],sx=[g,-w-g,-w/2],sy=[-h-g*0.3,g*0.3,-h/2];
  for(var n=0;n<=8;n++)sx.forEach(function(x){sy.forEach(function(y,k){
    if(n>0&&k===2)return;if(n===0&&x===-w/2&&k===2)return;
    var yy=n===0?y:(k===0?y-n*(h+1):y+n*(h+1));c.push([ax+x,ay+yy]);});});
  c.sort(function(a,b){return Math.hypot(a[0]+w/2-ax,a[1]+h/2-ay)-Math.hypot(b[0]+w/2-ax,b[1]+h/2-ay);});
  return c;}
var leaders={};
function leader(k){if(!leaders[k]){var g=$("labels");leaders[k]=el("line",{"class":"leader","data-for":k});
  g.insertBefore(leaders[k],g.firstChild);}return leaders[k];}
function placeLabels(){
  var V=visRect(),u=Math.max(view[2],V.w*0.6)/110,px=V.s,fs=Math.max(u*3.2,11*px),m=Math.max(u*1.2,6*px);
  // label coordinates: x right, y down (the labels group is not flipped)
  var L0=V.x,T0=-(V.y+V.h),R0=V.x+V.w,B0=-V.y;
  var boxes=[],obst=[];
  LB.forEach(function(o){if(o.p){var r=(o.pole?0.75:0.55)*u;obst.push([o.p[0]-r,-o.p[1]-r,2*r,2*r]);}});
  // the bosses around the joints: a soft obstacle (a label on a boss is hard to read)
  var br=D.boss_radius||0;
  LB.forEach(function(o){if(o.p&&!o.pole&&br>0)obst.push([o.p[0]-br,-o.p[1]-br,2*br,2*br,0.2]);});
  LB.forEach(function(o){var t=$("t-"+o.k),e=$("e-"+o.k);if(!t)return;
    if(!o.p){show(t,false);if(e)show(e,false);show(leader(o.k),false);t.removeAttribute("data-off");return;}
    var x=o.p[0],y=-o.p[1],off=x<L0+m||x>R0-m||y<T0+m||y>B0-m;
    var ax=Math.min(Math.max(x,L0+m),R0-m),ay=Math.min(Math.max(y,T0+m),B0-m);
    var nm=o.name||o.k;t.textContent=off?(nm+" ("+o.p[0].toFixed(1)+", "+o.p[1].toFixed(1)+")"):nm;
    if(off){t.setAttribute("data-off","1");}else t.removeAttribute("data-off");
    if(e){if(off){var dx=x-ax,dy=y-ay,n=Math.hypot(dx,dy)||1,ux=dx/n,uy=dy/n,a=1.6*fs/3.2*1.2;
        show(e,true);e.setAttribute("points",(ax+ux*a)+","+(ay+uy*a)+" "+(ax-uy*a*0.6)+","+(ay+ux*a*0.6)+" "+(ax+uy*a*0.6)+","+(ay-ux*a*0.6));
        obst.push([ax-a,ay-a,2*a,2*a]);}else show(e,false);}
    show(t,true);t.setAttribute("font-size",fs);t.setAttribute("stroke-width",fs*0.16);
    t.setAttribute("x",0);t.setAttribute("y",0);var bb=t.getBBox(),w=bb.width,h=bb.height,asc=-bb.y;
    var g=0.35*fs,best=null,bestA=Infinity,C=candidates(ax,ay,w,h,g);
    for(var c=0;c<C.length;c++){var bx=C[c][0],by=C[c][1],b=[bx,by,w,h],a=0;
      // tiers: off the drawing, then on another label (both all but forbidden), then marks
      // and bosses (soft: at most a few label areas in all, far below one tier)
      if(bx<L0||by<T0||bx+w>R0||by+h>B0)a+=1e6*fs*fs;
      var lo=0;for(var q=0;q<boxes.length;q++)lo+=ovl(b,boxes[q]);
      if(lo>0)a+=1e4*fs*fs+1e3*lo;
      for(q=0;q<obst.length;q++)a+=ovl(b,obst[q])*(obst[q][4]||1);
      if(a<bestA){bestA=a;best=b;if(a===0)break;}}
    t.setAttribute("x",best[0]-bb.x);t.setAttribute("y",best[1]+asc);
    // a leader from the point to its label when the label had to move away from it
    var ld=leader(o.k),nx=Math.min(Math.max(ax,best[0]),best[0]+w),ny=Math.min(Math.max(ay,best[1]),best[1]+h);
    if(Math.hypot(nx-ax,ny-ay)>0.9*fs){show(ld,true);ld.setAttribute("x1",ax);ld.setAttribute("y1",ay);
      ld.setAttribute("x2",nx);ld.setAttribute("y2",ny);}else show(ld,false);
    boxes.push([best[0]-px,best[1]-px,best[2]+2*px,best[3]+2*px]);});
  LB=[];}
function fmtP(p){return p?("("+p[0].toFixed(3)+", "+p[1].toFixed(3)+")"):"\u2013";}
function fmtN(v,d){return (v===null||v===undefined||!isFinite(v))?"\u2013":v.toFixed(d===undefined?3:d);}
function setText(id,s){var e=$(id);if(e)e.textContent=s;}
var R=window.cadgenReport={data:D,pose:-1,listeners:[],draws:0,bytes:bytes,bodyPose:bodyPose,
  onPose:function(f){this.listeners.push(f);if(this.pose>=0)f(this.pose);},
  setPose:function(i){i=Math.max(0,Math.min(N-1,Math.round(i)));this.pose=i;draw(i);
    for(var k=0;k<this.listeners.length;k++){try{this.listeners[k](i);}catch(e){console.error(e);}}}};
function draw(i){
  var u=view[2]/110;
  D.parts2d.forEach(function(p){var q=bodyPose(p.body,i),g=partEls[p.name];
    if(!q){show(g,false);return;}show(g,true);
    g.setAttribute("transform","translate("+q[0]+" "+q[1]+") rotate("+(q[2]*180/Math.PI)+")");});
  var j=G.joints;
  Object.keys(j).forEach(function(k){var p=j[k][i],e=jointEls[k];if(!p){show(e,false);return;}show(e,true);
    e.setAttribute("cx",p[0]);e.setAttribute("cy",p[1]);e.setAttribute("r",u*0.55);});
  var sk=D.kind==="fourbar"?[j.A0[i],j.A[i],j.T[i],j.B[i],j.A[i],j.B[i],j.B0[i]]:[j.O[i],j.A[i],j.T[i]];
  $("skel").setAttribute("points",sk.every(function(q){return q;})?poly(sk):"");
  var P=G.P[i],t=G.t[i],n=G.n[i];
  if(D.kind==="fourbar"){lineAB("x-A0A",j.A0[i],j.A[i]);lineAB("x-B0B",j.B0[i],j.B[i]);
    lineAB("x-AB",j.A[i],j.B[i]);lineAB("x-A0B0",j.A0[i],j.B0[i]);
    if(P&&G.Q[i])lineAB("l-axis",P,G.Q[i]);else show($("l-axis"),false);}
  lineThrough("l-tan",P,t);lineThrough("l-norm",P,n);
  circle("c-infl",G.ic[i],G.d_w[i]===null?null:G.d_w[i]/2);
  circle("c-tang",G.tc[i],G.d_t[i]===null?null:G.d_t[i]/2);
  var C=G.C[i],T=j.T[i];circle("c-osc",C,G.rho[i]);
  var cr=$("l-crad");if(C&&T){show(cr,true);cr.setAttribute("x1",T[0]);cr.setAttribute("y1",T[1]);cr.setAttribute("x2",C[0]);cr.setAttribute("y2",C[1]);}else show(cr,false);
  LB=[];mark("P",P);mark("W",G.W[i]);mark("C",C);if(hasQ)mark("Q",G.Q[i]);mark("J",G.J[i]);mark("U",G.U[i]);
  Object.keys(j).forEach(function(k){LB.push({k:"j-"+k,name:k,p:j[k][i]});});
  placeLabels();
  setText("angle","crank "+D.crank_deg[i].toFixed(2)+"\u00b0");
  setText("state",G.state[i]==="regular"?"":("pose: "+G.state[i]));
  setText("v-P",fmtP(P));setText("v-Q",hasQ?fmtP(G.Q[i]):"");setText("v-W",fmtP(G.W[i]));
  setText("v-d_w",G.state[i]==="translation"?"\u221e (the coupler translates)":fmtN(G.d_w[i])+" mm");setText("v-d_t",fmtN(G.d_t[i])+" mm");setText("v-J",fmtP(G.J[i]));
  setText("v-U",fmtP(G.U[i]));setText("v-T",fmtP(T));setText("v-C",fmtP(C));setText("v-rho",fmtN(G.rho[i])+" mm");
  setText("v-speed",fmtN(G.speed[i]));setText("v-omega",fmtN(G.omega[i],4));
  if(G.mu_deg)setText("v-mu",fmtN(G.mu_deg[i],2)+"\u00b0");
  // chart cursors
  var a=D.crank_deg[i];
  document.querySelectorAll("svg.chart").forEach(function(c){var ds=c.dataset;
    var x0=+ds.x0,x1=+ds.x1,p0=+ds.px0,p1=+ds.px1;
    if(ds.cursor==="angle"){var cu=c.querySelector(".cursor");var px=p0+(a-x0)/(x1-x0)*(p1-p0);
      cu.setAttribute("x1",px);cu.setAttribute("x2",px);show(cu,px>=p0-0.5&&px<=p1+0.5);}
    else if(ds.cursor==="zone"){var pt=c.querySelector(".cursor-pt");var lo=D.interval_deg[0],hi=D.interval_deg[1];
      var aa=a;while(aa<lo-1e-9&&D.full_turn)aa+=360;var inside=T&&aa>=lo-1e-9&&aa<=hi+1e-9;
      if(!inside){show(pt,false);return;}
      var s=(T[0]-Z.start[0])*Z.direction[0]+(T[1]-Z.start[1])*Z.direction[1],dv=T[0]*Z.normal[0]+T[1]*Z.normal[1]-Z.offset_mid;
      var y0=+ds.y0,y1=+ds.y1,q0=+ds.py0,q1=+ds.py1;show(pt,true);
      pt.setAttribute("cx",p0+(s-x0)/(x1-x0)*(p1-p0));pt.setAttribute("cy",q0+(dv-y0)/(y1-y0)*(q1-q0));}
  });
  R.draws++;svg.setAttribute("data-pose",i);
}
// slider, play
var sl=$("pose");sl.max=N-1;sl.value=D.start_index;
sl.addEventListener("input",function(){R.setPose(+sl.value);});
var playing=false,last=0,acc=0,dir=1,btn=$("play");
function step(ts){if(!playing)return;if(last){acc+=(ts-last)/1000*N/6;}last=ts;var k=Math.floor(acc);
  if(k>0){acc-=k;var i=R.pose+dir*k;
    if(D.full_turn){i=((i%N)+N)%N;}else if(i>=N-1){i=N-1;dir=-1;}else if(i<=0){i=0;dir=1;}
    sl.value=i;R.setPose(i);}
  requestAnimationFrame(step);}
btn.addEventListener("click",function(){playing=!playing;btn.textContent=playing?"pause":"play";last=0;acc=0;if(playing)requestAnimationFrame(step);});
// zoom / pan of the drawing
function zoom(f,cx,cy){if(cx===undefined){cx=view[0]+view[2]/2;cy=view[1]+view[3]/2;}
  view=[cx-(cx-view[0])*f,cy-(cy-view[1])*f,view[2]*f,view[3]*f];setView();draw(R.pose);}
$("zin").addEventListener("click",function(){zoom(1/1.5);});
$("zout").addEventListener("click",function(){zoom(1.5);});
$("zfit").addEventListener("click",function(){view=home.slice();setView();draw(R.pose);});
function toWorld(ev){var r=svg.getBoundingClientRect(),s=Math.max(view[2]/r.width,view[3]/r.height);
  var ox=(r.width-view[2]/s)/2,oy=(r.height-view[3]/s)/2;
  return [view[0]+(ev.clientX-r.left-ox)*s,view[1]+view[3]-(ev.clientY-r.top-oy)*s,s];}
svg.addEventListener("wheel",function(ev){ev.preventDefault();var w=toWorld(ev);zoom(Math.exp(ev.deltaY*0.0015),w[0],w[1]);},{passive:false});
var drag=null;
svg.addEventListener("pointerdown",function(ev){drag=[ev.clientX,ev.clientY];svg.setPointerCapture(ev.pointerId);});
svg.addEventListener("pointermove",function(ev){if(!drag)return;var w=toWorld(ev),s=w[2];
  view[0]-=(ev.clientX-drag[0])*s;view[1]+=(ev.clientY-drag[1])*s;drag=[ev.clientX,ev.clientY];setView();draw(R.pose);});
window.addEventListener("resize",function(){if(R.pose>=0)draw(R.pose);});
svg.addEventListener("pointerup",function(){drag=null;});
R.setPose(D.start_index);
})();
