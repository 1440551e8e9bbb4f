# mrtmp scene generate --objects 64 --seed 2: r1's first IK branch for o7's side grasp at
# 0.87 rad cannot make the straight approach; its second branch can.
mrtmp_scene: 1
name: clutter_r2_n64_c50_s2
table:
  pose: {position: [0, 0, 0.75], yaw: 0}
  size: [0.9, 1]
  thickness: 0.05
robots:
  - id: r1
    description: mrtmp://robots/panda.urdf
    base: {position: [-0.55, 0, 0.75], yaw: 0}
    initial_joints: [0, -0.785398163, 0, -2.35619449, 0, 1.57079633, 0.785398163, 0.04]
  - id: r2
    description: mrtmp://robots/panda.urdf
    base: {position: [0.55, 0, 0.75], yaw: 3.14159265359}
    initial_joints: [0, -0.785398163, 0, -2.35619449, 0, 1.57079633, 0.785398163, 0.04]
safe_regions:
  - id: safe_r1
    pose: {position: [-0.65, -0.51, 0.75], yaw: 0}
    size: [0.36, 0.48]
  - id: safe_r1_left
    pose: {position: [-0.65, 0.51, 0.75], yaw: 0}
    size: [0.36, 0.48]
  - id: safe_r2
    pose: {position: [0.65, 0.51, 0.75], yaw: 3.14159265359}
    size: [0.36, 0.48]
  - id: safe_r2_left
    pose: {position: [0.65, -0.51, 0.75], yaw: 3.14159265359}
    size: [0.36, 0.48]
targets: [o64, o30]
objects:
  - {id: o1, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.0945517229393, -0.454760797754, 0.81], yaw: 0.611446673952}}
  - {id: o2, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.0668283717073, -0.297046008081, 0.81], yaw: 1.98552371073}}
  - {id: o3, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.310577951554, -0.233144971657, 0.81], yaw: 0.159188171921}}
  - {id: o4, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.159292667123, 0.376361694243, 0.81], yaw: -1.78453500967}}
  - {id: o5, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.102372862603, -0.0667696104754, 0.81], yaw: 0.307280697686}}
  - {id: o6, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.256500990308, 0.238448008753, 0.81], yaw: -0.817316593296}}
  - {id: o7, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.3489006997, -0.30135009853, 0.81], yaw: -1.22556510329}}
  - {id: o8, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.355651431676, 0.238922941169, 0.81], yaw: -1.12547965535}}
  - {id: o9, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.0946251807308, 0.332125427787, 0.81], yaw: -1.69539388046}}
  - {id: o10, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.306198821575, 0.432603620355, 0.81], yaw: 0.288875208586}}
  - {id: o11, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.176999928688, 0.246147501471, 0.81], yaw: -2.38248425236}}
  - {id: o12, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.242230207573, -0.10150924973, 0.81], yaw: 0.580359756699}}
  - {id: o13, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.137322308607, 0.45677033487, 0.81], yaw: 0.77528082825}}
  - {id: o14, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.0710614695342, -0.348880534061, 0.81], yaw: 0.224309424329}}
  - {id: o15, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.0340713540523, -0.0186698638787, 0.81], yaw: -0.371874544632}}
  - {id: o16, shape: box, size: [0.055, 0.055, 0.12], mass: 0.2, pose: {position: [-0.123089269686, 0.143677459652, 0.81], yaw: -1.71922715815}}
  - {id: o17, shape: box, size: [0.055, 0.055, 0.12], mass: 0.2, pose: {position: [0.0204907868997, -0.380017123563, 0.81], yaw: 0.29175101856}}
  - {id: o18, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.16673370827, 0.295629445765, 0.81], yaw: 1.69901320436}}
  - {id: o19, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.174291475392, -0.447406369673, 0.81], yaw: 1.12915455883}}
  - {id: o20, shape: box, size: [0.055, 0.055, 0.12], mass: 0.2, pose: {position: [0.385890094644, -0.438484367318, 0.81], yaw: 2.00519647872}}
  - {id: o21, shape: box, size: [0.055, 0.055, 0.12], mass: 0.2, pose: {position: [0.311987837864, -0.324517629261, 0.81], yaw: -1.0905401231}}
  - {id: o22, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.254387880945, 0.450552648678, 0.81], yaw: -2.9668434381}}
  - {id: o23, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.180087538309, -0.394764779394, 0.81], yaw: -0.26338130076}}
  - {id: o24, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.165469114079, -0.0896020056853, 0.81], yaw: 2.39815736541}}
  - {id: o25, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.0572593962111, 0.211863473962, 0.81], yaw: -0.581818880409}}
  - {id: o26, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.341992292752, 0.308019217442, 0.81], yaw: 0.227975652728}}
  - {id: o27, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.131047278236, 0.0746834613921, 0.81], yaw: 2.53106400924}}
  - {id: o28, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.196153624512, -0.23640119075, 0.81], yaw: 2.43660881055}}
  - {id: o29, shape: box, size: [0.055, 0.055, 0.12], mass: 0.2, pose: {position: [-0.252938037916, 0.23191601441, 0.81], yaw: -2.295872996}}
  - {id: o30, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.346144849596, 0.348556082091, 0.81], yaw: -2.0634308377}}
  - {id: o31, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.147006662633, -0.362740038983, 0.81], yaw: 0.496677000518}}
  - {id: o32, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.115552976942, 0.115504035227, 0.81], yaw: -1.20330120766}}
  - {id: o33, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.0551213563301, -0.21366728148, 0.81], yaw: 0.839165224825}}
  - {id: o34, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.236864607622, -0.0194465578573, 0.81], yaw: 1.47516950318}}
  - {id: o35, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.113580169292, -0.166466578324, 0.81], yaw: -0.711591906793}}
  - {id: o36, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.0493287919339, 0.0563679808366, 0.81], yaw: 0.853038710067}}
  - {id: o37, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.305946779841, -0.420362639102, 0.81], yaw: -2.75073602861}}
  - {id: o38, shape: box, size: [0.055, 0.055, 0.12], mass: 0.2, pose: {position: [0.0728946934041, 0.443934052936, 0.81], yaw: -1.48016397458}}
  - {id: o39, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.317454424114, -0.217496583524, 0.81], yaw: -1.08859230339}}
  - {id: o40, shape: box, size: [0.055, 0.055, 0.12], mass: 0.2, pose: {position: [-0.0978249394206, -0.217282427289, 0.81], yaw: 1.99608599467}}
  - {id: o41, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.168619590927, 0.0553217889769, 0.81], yaw: 2.62862273484}}
  - {id: o42, shape: box, size: [0.055, 0.055, 0.12], mass: 0.2, pose: {position: [-0.0281360894743, 0.412906517674, 0.81], yaw: -1.24783857965}}
  - {id: o43, shape: box, size: [0.055, 0.055, 0.12], mass: 0.2, pose: {position: [-0.165260275851, -0.0127218724028, 0.81], yaw: 0.209888789079}}
  - {id: o44, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.299167452817, -0.393693999407, 0.81], yaw: -2.74353925796}}
  - {id: o45, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.0333357604808, 0.275051155772, 0.81], yaw: -1.60404972819}}
  - {id: o46, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.0373422950126, -0.133009300042, 0.81], yaw: 1.42248534913}}
  - {id: o47, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.168992877012, -0.166264472822, 0.81], yaw: -1.78116267389}}
  - {id: o48, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.0284779747447, 0.0561353767805, 0.81], yaw: 3.07234789303}}
  - {id: o49, shape: box, size: [0.055, 0.055, 0.12], mass: 0.2, pose: {position: [-0.391515475756, 0.413598318896, 0.81], yaw: -2.17517175252}}
  - {id: o50, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.392416997561, 0.459214664857, 0.81], yaw: -2.13411137175}}
  - {id: o51, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.033983459541, 0.132552833481, 0.81], yaw: -0.508141195328}}
  - {id: o52, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.262771433005, 0.12082670576, 0.81], yaw: 1.40986321459}}
  - {id: o53, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.21533524797, 0.141177333732, 0.81], yaw: 2.40418098409}}
  - {id: o54, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.240324644184, -0.0604883294258, 0.81], yaw: 0.159243451005}}
  - {id: o55, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.403700990747, 0.287759873887, 0.81], yaw: -1.26824968301}}
  - {id: o56, shape: box, size: [0.055, 0.055, 0.12], mass: 0.2, pose: {position: [0.257755748587, 0.350800673806, 0.81], yaw: 1.9164322389}}
  - {id: o57, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.0816448616147, -0.437570294441, 0.81], yaw: -0.873534488383}}
  - {id: o58, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.401603558758, -0.284091855545, 0.81], yaw: -2.99276266168}}
  - {id: o59, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.251899255615, 0.3377275217, 0.81], yaw: -1.51874587259}}
  - {id: o60, shape: box, size: [0.055, 0.055, 0.12], mass: 0.2, pose: {position: [0.0991311434991, 0.00966801771531, 0.81], yaw: 1.90294084461}}
  - {id: o61, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.322051894006, 0.272823154135, 0.81], yaw: 2.46160922849}}
  - {id: o62, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.085248840058, 0.368373397745, 0.81], yaw: 1.18304990716}}
  - {id: o63, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.230183470981, -0.36243759954, 0.81], yaw: -2.86477054576}}
  - {id: o64, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.141236236187, -0.237149103565, 0.81], yaw: -2.32109058949}}
