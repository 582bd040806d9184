// Entry of the vendored three.js bundle (see README.md): only what mobilitylab's viewer uses.
export {
  WebGLRenderer, Scene, PerspectiveCamera, Group, Mesh, BufferGeometry, BufferAttribute,
  MeshStandardMaterial, MeshBasicMaterial, LineBasicMaterial, LineSegments, AmbientLight,
  DirectionalLight, HemisphereLight, Color, Vector3, Quaternion, Box3, Sphere, Sprite, SpriteMaterial,
  CanvasTexture, SRGBColorSpace, DoubleSide
} from 'three';
export { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
