# mrtmp-bench-clutter's layout of 32 objects, seed 4: c11 stands between r1 and c21, 2.7 cm
# from it, in the way of every grasp of it at the normal 5 mm padding
# (tests/system/tmp_sim_test.cpp, ObjectsMillimetresApartArePickedAtTheFinePadding).
mrtmp_scene: 1
name: clutter_bench_32-objects-seed-4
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
targets: [c21, c4, c23, c24]
objects:
  - {id: c1, shape: cylinder, radius: 0.0264001000314, height: 0.122439110664, mass: 0.2, pose: {position: [0.390118435128, 0.125719278911, 0.811219555332], yaw: -1.69326100368}}
  - {id: c2, shape: cylinder, radius: 0.029994323372, height: 0.138102560004, mass: 0.2, pose: {position: [-0.114562921851, -0.10405674842, 0.819051280002], yaw: -0.752621113568}}
  - {id: c3, shape: box, size: [0.0439040386784, 0.059714260913, 0.124719105805], mass: 0.2, pose: {position: [-0.1147019722, 0.168881393681, 0.812359552903], yaw: 2.77676575752}}
  - {id: c4, shape: cylinder, radius: 0.0285736163772, height: 0.116141485012, mass: 0.2, pose: {position: [0.0755191557003, 0.243959912712, 0.808070742506], yaw: -1.08507908778}}
  - {id: c5, shape: box, size: [0.0541389955219, 0.0557443330228, 0.119731651346], mass: 0.2, pose: {position: [0.0514028212856, -0.15961814939, 0.809865825673], yaw: -0.767260051702}}
  - {id: c6, shape: cylinder, radius: 0.0328539692565, height: 0.107447013915, mass: 0.2, pose: {position: [0.366550411659, 0.057258908325, 0.803723506957], yaw: -0.105710115474}}
  - {id: c7, shape: cylinder, radius: 0.0316847045923, height: 0.107227268751, mass: 0.2, pose: {position: [-0.163822986707, -0.205804028099, 0.803613634376], yaw: -1.45072845644}}
  - {id: c8, shape: cylinder, radius: 0.0269086220551, height: 0.124111907398, mass: 0.2, pose: {position: [-0.014474257481, 0.168489284149, 0.812055953699], yaw: 1.72378933955}}
  - {id: c9, shape: box, size: [0.0412975850671, 0.0486816149698, 0.126206185516], mass: 0.2, pose: {position: [-0.237259243616, -0.234671993899, 0.813103092758], yaw: -1.44558738659}}
  - {id: c10, shape: cylinder, radius: 0.0295955744627, height: 0.117873214826, mass: 0.2, pose: {position: [-0.223908249887, 0.258364870777, 0.808936607413], yaw: 2.07301257206}}
  - {id: c11, shape: cylinder, radius: 0.0259512933739, height: 0.122311214458, mass: 0.2, pose: {position: [-0.397591441607, -0.0147757789202, 0.811155607229], yaw: 0.959072962212}}
  - {id: c12, shape: box, size: [0.0468420929399, 0.0400887019793, 0.12787085189], mass: 0.2, pose: {position: [-0.230496027195, 0.0569460772813, 0.813935425945], yaw: -2.68511930131}}
  - {id: c13, shape: cylinder, radius: 0.0314734764489, height: 0.13151372848, mass: 0.2, pose: {position: [0.301913422534, -0.222368441876, 0.81575686424], yaw: -1.98596105331}}
  - {id: c14, shape: cylinder, radius: 0.0347010004465, height: 0.125799263082, mass: 0.2, pose: {position: [0.345999440027, -0.374151522696, 0.812899631541], yaw: 2.76175102831}}
  - {id: c15, shape: cylinder, radius: 0.0280042945871, height: 0.109765871851, mass: 0.2, pose: {position: [0.395143953685, -0.283015751227, 0.804882935926], yaw: -1.12347088264}}
  - {id: c16, shape: box, size: [0.059551809122, 0.0558977499698, 0.10494006695], mass: 0.2, pose: {position: [-0.0981306482157, -0.376749963654, 0.802470033475], yaw: -3.13004424847}}
  - {id: c17, shape: cylinder, radius: 0.0336449429708, height: 0.139209147869, mass: 0.2, pose: {position: [0.254923000641, -0.352332129491, 0.819604573935], yaw: 2.37504714711}}
  - {id: c18, shape: cylinder, radius: 0.0283464101191, height: 0.137103811457, mass: 0.2, pose: {position: [-0.339059276328, 0.198049202732, 0.818551905729], yaw: 0.854761601755}}
  - {id: c19, shape: cylinder, radius: 0.026437180782, height: 0.116811847654, mass: 0.2, pose: {position: [0.0995523391724, -0.449511954471, 0.808405923827], yaw: -1.28989169501}}
  - {id: c20, shape: cylinder, radius: 0.0275282909596, height: 0.120164691777, mass: 0.2, pose: {position: [0.20729163832, 0.263094305772, 0.810082345889], yaw: -2.31466309716}}
  - {id: c21, shape: cylinder, radius: 0.0258546806665, height: 0.123007112076, mass: 0.2, pose: {position: [-0.321992261663, -0.035787911189, 0.811503556038], yaw: 0.500059893857}}
  - {id: c22, shape: cylinder, radius: 0.0254006519557, height: 0.124730542932, mass: 0.2, pose: {position: [-0.274550223879, 0.119031183843, 0.812365271466], yaw: -0.533575846947}}
  - {id: c23, shape: box, size: [0.056223240939, 0.0404096060773, 0.132628456238], mass: 0.2, pose: {position: [0.166767779857, -0.40586489842, 0.816314228119], yaw: 2.99839615624}}
  - {id: c24, shape: cylinder, radius: 0.0267079868458, height: 0.125483012085, mass: 0.2, pose: {position: [-0.361481261965, -0.255794427029, 0.812741506042], yaw: 0.975139063467}}
  - {id: c25, shape: cylinder, radius: 0.0321420946569, height: 0.122281242826, mass: 0.2, pose: {position: [-0.2917253647, 0.429572593492, 0.811140621413], yaw: -1.94663481763}}
  - {id: c26, shape: cylinder, radius: 0.0340134379957, height: 0.137863056406, mass: 0.2, pose: {position: [-0.340063472253, 0.276810835149, 0.818931528203], yaw: 1.32050648935}}
  - {id: c27, shape: cylinder, radius: 0.0307240059772, height: 0.136270856373, mass: 0.2, pose: {position: [-0.202873776116, -0.0844573377208, 0.818135428186], yaw: -0.581565844772}}
  - {id: c28, shape: cylinder, radius: 0.0341717157221, height: 0.125667442131, mass: 0.2, pose: {position: [-0.0174587041802, -0.240020244922, 0.812833721066], yaw: 1.77697601501}}
  - {id: c29, shape: cylinder, radius: 0.0298854013784, height: 0.127655835277, mass: 0.2, pose: {position: [-0.200183332767, -0.351305833046, 0.813827917639], yaw: -1.14550059995}}
  - {id: c30, shape: cylinder, radius: 0.0333329457612, height: 0.112434135635, mass: 0.2, pose: {position: [0.12698496724, 0.396437109055, 0.806217067817], yaw: 2.02222937069}}
  - {id: c31, shape: cylinder, radius: 0.028271596812, height: 0.114107692617, mass: 0.2, pose: {position: [-0.30886717668, -0.300411489564, 0.807053846308], yaw: 0.16648055597}}
  - {id: c32, shape: cylinder, radius: 0.0262167196357, height: 0.100625920551, mass: 0.2, pose: {position: [-0.0217739468244, 0.393190121195, 0.800312960275], yaw: 1.28638987611}}
