(function(){
"use strict";
var R=window.cadgenReport,note=document.getElementById("note3d"),canvas=document.getElementById("c3d");
var src=document.getElementById("cadgen-mesh");
if(!src){note.textContent="3D view: no meshes (the design was not built).";return;}
if(typeof CADGEN_THREE==="undefined"){note.textContent="3D view: three.js did not load.";return;}
var T=CADGEN_THREE,M=JSON.parse(src.textContent);
var renderer;
try{renderer=new T.WebGLRenderer({canvas:canvas,antialias:true,preserveDrawingBuffer:true});}
catch(e){note.textContent="3D view unavailable: WebGL could not start.";return;}
renderer.setPixelRatio(Math.min(window.devicePixelRatio||1,2));
var scene=new T.Scene();scene.background=new T.Color(0xf3f4f6);
var cam=new T.PerspectiveCamera(30,1,1,100000);cam.up.set(0,0,1);
scene.add(new T.HemisphereLight(0xffffff,0x7c838c,2.0));
var sun=new T.DirectionalLight(0xffffff,2.2);sun.position.set(0.6,-0.9,1.6);scene.add(sun);
var sun2=new T.DirectionalLight(0xffffff,0.7);sun2.position.set(-1,0.8,0.4);scene.add(sun2);
var bytes=R.bytes,geos={},meshes={},box=new T.Box3();
Object.keys(M.items).forEach(function(k){var it=M.items[k],g=new T.BufferGeometry();
  g.setAttribute("position",new T.BufferAttribute(new Float32Array(bytes(it.pos)),3));
  var idx=bytes(it.idx);g.setIndex(new T.BufferAttribute(it.index==="u16"?new Uint16Array(idx):new Uint32Array(idx),1));g.computeVertexNormals();
  g.computeBoundingSphere();geos[k]={g:g,e:new T.EdgesGeometry(g,35)};});
M.parts.forEach(function(p){
  var c=new T.Color().setRGB(p.colour[0],p.colour[1],p.colour[2],T.SRGBColorSpace);
  var mat=new T.MeshStandardMaterial({color:c,metalness:0.15,roughness:0.55,flatShading:true,
    polygonOffset:true,polygonOffsetFactor:1,polygonOffsetUnits:1});
  var m=new T.Mesh(geos[p.item].g,mat);m.matrixAutoUpdate=false;m.name=p.name;
  var ln=new T.LineSegments(geos[p.item].e,new T.LineBasicMaterial({color:0x2a2f36,transparent:true,opacity:0.35}));
  ln.matrixAutoUpdate=false;m.add(ln);scene.add(m);meshes[p.name]=m;});
// a part's matrix: its body's planar motion at pose i, lifted to the part's z
function setPose(i){M.parts.forEach(function(p){var q=R.bodyPose(p.body,i),m=meshes[p.name];
  if(!q){m.visible=false;return;}m.visible=true;var c=Math.cos(q[2]),s=Math.sin(q[2]);
  m.matrix.set(c,-s,0,q[0],s,c,0,q[1],0,0,1,p.z,0,0,0,1);
  m.matrixWorldNeedsUpdate=true;});}
// frame the whole motion: bounding box over a few poses
var n=R.data.frames;for(var s=0;s<n;s+=Math.max(1,Math.floor(n/12))){setPose(s);scene.updateMatrixWorld(true);
  Object.keys(meshes).forEach(function(k){if(meshes[k].visible)box.expandByObject(meshes[k]);});}
var ctr=box.getCenter(new T.Vector3()),rad=box.getSize(new T.Vector3()).length()/2;
var az=-0.55,el=0.75,dist=rad/Math.sin(cam.fov*Math.PI/360)*0.92;
function place(){cam.position.set(ctr.x+dist*Math.cos(el)*Math.sin(az),ctr.y-dist*Math.cos(el)*Math.cos(az),ctr.z+dist*Math.sin(el));
  cam.lookAt(ctr);cam.near=dist/100;cam.far=dist*10;cam.updateProjectionMatrix();}
var frames=0;
function render(){renderer.render(scene,cam);frames++;canvas.setAttribute("data-frames",frames);canvas.setAttribute("data-pose",R.pose);}
function resize(){var w=canvas.clientWidth,h=canvas.clientHeight;if(!w||!h)return;renderer.setSize(w,h,false);cam.aspect=w/h;place();render();}
new ResizeObserver(resize).observe(canvas);
var drag=null;
canvas.addEventListener("pointerdown",function(e){drag=[e.clientX,e.clientY];canvas.setPointerCapture(e.pointerId);});
canvas.addEventListener("pointermove",function(e){if(!drag)return;az-=(e.clientX-drag[0])*0.008;
  el=Math.max(-1.5,Math.min(1.5,el+(e.clientY-drag[1])*0.008));drag=[e.clientX,e.clientY];place();render();});
canvas.addEventListener("pointerup",function(){drag=null;});
canvas.addEventListener("wheel",function(e){e.preventDefault();dist*=Math.exp(e.deltaY*0.0012);place();render();},{passive:false});
R.three={matrix:function(name){return Array.prototype.slice.call(meshes[name].matrix.elements);},
  visible:function(name){return meshes[name].visible;},parts:Object.keys(meshes)};
note.textContent=M.parts.length+" parts, three.js "+M.three_version+(M.notes.length?" ("+M.notes.join("; ")+")":"");
place();
R.onPose(function(i){setPose(i);render();});
})();
