;;; The navigation model of "Cognitive Robotics: Analysis of Preconditions and
;;; Implementation of a Cognitive Robotic System for Navigation Tasks"
;;; (section "The Model", Figure 4), for cognav's ACT-R engine.
;;;
;;; The robot explores a maze it has never seen and learns its way to the
;;; goal. It perceives the world only through its robot modules:
;;;   nxt-visual    the colour sensor; a floor colour change shows up in the
;;;                 visicon, so visual-location tells the model
;;;   nxt-distance  the ultrasonic sensor (distance straight ahead, cm)
;;;   nxt-touched   the bumper touch sensors
;;;   nxt-motor     the drive: forward, stop, turn-right, turn-left, turn-around
;;; Floor colours (docs/maze.md): white clear way, green junction, red wall
;;; ahead (a curve or a dead end), blue goal.
;;;
;;; Knowledge (declarative memory):
;;;   movement  (direction counter): every step or turn; the motor module
;;;             reports it when the motion is done and it enters DM.
;;;   junction  (north east south west turn performance): a junction, known
;;;             by the distances measured in the four compass directions
;;;             (in whole cells, 0 = wall), and one way taken from it with
;;;             its performance: seconds from its last use to the goal,
;;;             smaller is better, -1 = taken but not yet rated, 10000 = a
;;;             dead end, 5000 = very poor (a purged branch or a loop).
;;;   waypoint, goal-distance: the distance computation (steps counted
;;;             between junctions, each junction's distance to the goal).
;;;
;;; The host (crate navigation) provides the model's Lisp functions: compass
;;; arithmetic (right-of, left-of, back-of), the weighing of a junction's ways
;;; (weigh-ways: explore a new branch or take the best known way, chosen at
;;; random, the conservative choice the likelier the better the best known
;;; way), best-known, and the bookkeeping of the run (use-junction,
;;; mark-dead-end, mark-loop, purge-branch, rate-run: the rating function,
;;; policy iteration as in the paper; goal-distances; restart).
;;;
;;; The three strategies of the paper differ only in the utilities of
;;; EXPLORE-RIGHT, EXPLORE-STRAIGHT and EXPLORE-LEFT, which the host sets
;;; after loading this file (see docs/navigation.md):
;;;   deterministic  fixed bonus: right 2, straight 1, left 0, no noise
;;;   random         equal utilities, :egs noise, :ul utility learning with a
;;;                  reward at the goal and a penalty at dead ends
;;;   gaussian       :utility-offsets adds act-r-noise (s = 0.5) around 4, 2, 0

(clear-all)

(define-model navigation

  (sgp :esc t :lf 0.05 :trace-detail medium
       :declarative-finst-span 2.0 :declarative-num-finsts 4
       ;; counting (distance computation) retrieves number facts with partial
       ;; matching and a little noise; junctions are recognised exactly
       ;; (:mp-value nil in their requests), and no retrieval fails on noise
       :mp 1.0 :ans 0.1 :rt -1.5)

  (chunk-type nav state heading counter choice target way counting steps
              from-north from-east from-south from-west
              north east south west
              right-dir straight-dir left-dir back-dir
              right-dist straight-dist left-dist back-dist
              right-perf straight-perf left-perf back-perf)
  (chunk-type junction north east south west turn performance)
  (chunk-type movement direction counter)
  (chunk-type obstacle distance)
  ;; Distance computation (after Act-Rientierung): numbers are chunks, a
  ;; number fact says which number follows which, adjacent numbers are
  ;; similar, so counting by retrieval sometimes skips or repeats a number.
  (chunk-type number-fact number next)
  (chunk-type waypoint from-north from-east from-south from-west
              north east south west steps)
  (chunk-type goal-distance north east south west steps)
  (define-chunks n0 n1 n2 n3 n4 n5 n6 n7 n8 n9 n10 n11 n12 n13 n14 n15 n16
    yes wait waypoint distances)
  (add-dm (f0 isa number-fact number n0 next n1) (f1 isa number-fact number n1 next n2)
          (f2 isa number-fact number n2 next n3) (f3 isa number-fact number n3 next n4)
          (f4 isa number-fact number n4 next n5) (f5 isa number-fact number n5 next n6)
          (f6 isa number-fact number n6 next n7) (f7 isa number-fact number n7 next n8)
          (f8 isa number-fact number n8 next n9) (f9 isa number-fact number n9 next n10)
          (f10 isa number-fact number n10 next n11) (f11 isa number-fact number n11 next n12)
          (f12 isa number-fact number n12 next n13) (f13 isa number-fact number n13 next n14)
          (f14 isa number-fact number n14 next n15) (f15 isa number-fact number n15 next n16))
  (set-similarities (n0 n1 -0.5) (n1 n2 -0.5) (n2 n3 -0.5) (n3 n4 -0.5) (n4 n5 -0.5)
                    (n5 n6 -0.5) (n6 n7 -0.5) (n7 n8 -0.5) (n8 n9 -0.5) (n9 n10 -0.5)
                    (n10 n11 -0.5) (n11 n12 -0.5) (n12 n13 -0.5) (n13 n14 -0.5)
                    (n14 n15 -0.5) (n15 n16 -0.5))

  (define-chunks north east south west forwards
    forward stop turn-right turn-left turn-around on off
    begin driving looking measure-front read-front turn-1 measure-right
    read-right turn-2 measure-back read-back turn-3 measure-left read-left
    recognise recalling weigh decide go depart
    wall-right wall-read-right wall-turn wall-left wall-read-left dead-end
    goal rate restart
    explore exploit purge loop right straight left back none)

  ;; ------------------------------------------------------------------
  ;; Driving: forward until the floor colour changes.

  (p start-run
     "Drive on; a colour seen while standing and turning is old news."
     =goal> state begin counter =c
     ==>
     !bind! =n (+ =c 1)
     +nxt-visual> light on
     -visual-location>
     +nxt-motor> cmd forward direction forwards counter =n
     =goal> state driving counter =n counting yes)

  ;; Counting the steps (forward movements) since the last junction.

  (p count-step
     =goal> state driving counting yes steps =s
     ?retrieval> state free buffer empty
     ==>
     +retrieval> isa number-fact number =s
     =goal> counting wait)

  (p counted
     =goal> counting wait
     =retrieval> isa number-fact next =n
     ==>
     =goal> steps =n counting nil)

  (p count-lost
     =goal> counting wait
     ?retrieval> buffer failure
     ==>
     =goal> counting nil)

  (p false-alarm
     "Back on white floor: keep going."
     =goal> state driving
     =visual-location> color white
     ==>)

  (p see-patch
     "A coloured patch: look at it."
     =goal> state driving
     =visual-location> - color white
     ==>
     +visual> cmd move-attention screen-pos =visual-location
     =goal> state looking)

  (p bumped
     "The bumper touched a wall: stop and treat it as a wall ahead."
     =goal> state driving
     ?nxt-touched> touched true
     ==>
     +nxt-motor> cmd stop
     =goal> state wall-right)

  (p see-junction
     =goal> state looking
     =visual> color green
     ==>
     +nxt-motor> cmd stop
     +visual> cmd clear
     =goal> state measure-front)

  (p see-wall-ahead
     =goal> state looking
     =visual> color red
     ==>
     +nxt-motor> cmd stop
     +visual> cmd clear
     =goal> state wall-right)

  (p see-goal
     =goal> state looking
     =visual> color blue
     ==>
     +nxt-motor> cmd stop
     +visual> cmd clear
     +nxt-visual> light off
     -imaginal>
     =goal> state rate)

  (p see-nothing-special
     =goal> state looking
     =visual> - color green - color red - color blue
     ==>
     +visual> cmd clear
     =goal> state driving)

  ;; ------------------------------------------------------------------
  ;; A junction: measure straight ahead, then turn right three times and
  ;; measure each way (the distance module needs two productions: the
  ;; request and the reading).

  (p measure-front
     =goal> state measure-front
     ==>
     +nxt-distance> isa obstacle
     =goal> state read-front)

  (p read-front
     =goal> state read-front heading =h
     =nxt-distance> distance =d
     ==>
     !bind! =cells (floor (/ (+ =d 10) 50))
     =goal> =h =cells straight-dist =cells straight-dir =h state turn-1)

  (p turn-1
     =goal> state turn-1 heading =h counter =c
     ==>
     !bind! =r (right-of =h)
     !bind! =n (+ =c 1)
     +nxt-motor> cmd turn-right direction =r counter =n
     =goal> heading =r counter =n state measure-right)

  (p measure-right
     =goal> state measure-right
     ?nxt-motor> state free
     ==>
     +nxt-distance> isa obstacle
     =goal> state read-right)

  (p read-right
     =goal> state read-right heading =h
     =nxt-distance> distance =d
     ==>
     !bind! =cells (floor (/ (+ =d 10) 50))
     =goal> =h =cells right-dist =cells right-dir =h state turn-2)

  (p turn-2
     =goal> state turn-2 heading =h counter =c
     ==>
     !bind! =r (right-of =h)
     !bind! =n (+ =c 1)
     +nxt-motor> cmd turn-right direction =r counter =n
     =goal> heading =r counter =n state measure-back)

  (p measure-back
     =goal> state measure-back
     ?nxt-motor> state free
     ==>
     +nxt-distance> isa obstacle
     =goal> state read-back)

  (p read-back
     =goal> state read-back heading =h
     =nxt-distance> distance =d
     ==>
     !bind! =cells (floor (/ (+ =d 10) 50))
     =goal> =h =cells back-dist =cells back-dir =h state turn-3)

  (p turn-3
     =goal> state turn-3 heading =h counter =c
     ==>
     !bind! =r (right-of =h)
     !bind! =n (+ =c 1)
     +nxt-motor> cmd turn-right direction =r counter =n
     =goal> heading =r counter =n state measure-left)

  (p measure-left
     =goal> state measure-left
     ?nxt-motor> state free
     ==>
     +nxt-distance> isa obstacle
     =goal> state read-left)

  (p read-left
     =goal> state read-left heading =h
     =nxt-distance> distance =d
     ==>
     !bind! =cells (floor (/ (+ =d 10) 50))
     =goal> =h =cells left-dist =cells left-dir =h state recognise
            right-perf none straight-perf none left-perf none back-perf none)

  ;; ------------------------------------------------------------------
  ;; Recognising the junction: retrieve the junction chunks with these
  ;; distances again and again (each only once) until retrieval fails; each
  ;; one tells a way already taken and its performance.

  (p file-junction
     "The junction chunk built when a new way was taken goes to memory
      before recognising, so that the way is known when the robot is back."
     =goal> state recognise
     =imaginal>
     ==>
     -imaginal>)

  (p recall-junction
     =goal> state recognise north =n east =e south =s west =w
     ?imaginal> state free buffer empty
     ==>
     +retrieval> isa junction north =n east =e south =s west =w
                 - turn nil :recently-retrieved nil :mp-value nil
     =goal> state recalling)

  (p known-right
     =goal> state recalling right-dir =t
     =retrieval> turn =t performance =p
     ==>
     =goal> right-perf =p state recognise)

  (p known-straight
     =goal> state recalling straight-dir =t
     =retrieval> turn =t performance =p
     ==>
     =goal> straight-perf =p state recognise)

  (p known-left
     =goal> state recalling left-dir =t
     =retrieval> turn =t performance =p
     ==>
     =goal> left-perf =p state recognise)

  (p known-back
     =goal> state recalling back-dir =t
     =retrieval> turn =t performance =p
     ==>
     =goal> back-perf =p state recognise)

  (p recalled-all
     =goal> state recalling
     ?retrieval> buffer failure
     ==>
     =goal> state waypoint)

  ;; A waypoint: the steps counted from the last junction to this one.

  (p note-waypoint
     =goal> state waypoint from-north =fn from-east =fe from-south =fs from-west =fw
            north =n east =e south =s west =w steps =st
     ?imaginal> state free
     ==>
     +imaginal> isa waypoint from-north =fn from-east =fe from-south =fs from-west =fw
                north =n east =e south =s west =w steps =st
     =goal> state weigh from-north =n from-east =e from-south =s from-west =w steps n0)

  (p first-junction
     =goal> state waypoint from-north nil north =n east =e south =s west =w
     ==>
     =goal> state weigh from-north =n from-east =e from-south =s from-west =w steps n0)

  ;; ------------------------------------------------------------------
  ;; Deciding: a new branch (perimeter strategy) or the best known way.

  (p weigh-ways
     =goal> state weigh
            right-dist =rd straight-dist =sd left-dist =ld
            right-perf =rp straight-perf =sp left-perf =lp
     ==>
     !bind! =choice (weigh-ways =rd =sd =ld =rp =sp =lp)
     =goal> choice =choice state decide)

  (p explore-right
     =goal> state decide choice explore - right-dist 0 right-perf none right-dir =d
     ==>
     =goal> target right way =d state go)

  (p explore-straight
     =goal> state decide choice explore - straight-dist 0 straight-perf none straight-dir =d
     ==>
     =goal> target straight way =d state go)

  (p explore-left
     =goal> state decide choice explore - left-dist 0 left-perf none left-dir =d
     ==>
     =goal> target left way =d state go)

  (p exploit
     =goal> state decide choice exploit
            right-perf =rp straight-perf =sp left-perf =lp
            right-dir =r straight-dir =s left-dir =l back-dir =b
     ==>
     !bind! =rel (best-known =rp =sp =lp)
     !bind! =d (direction-of =rel =r =s =l =b)
     =goal> target =rel way =d state go)

  (p purge-branch
     "No selectable way: this branch is dead. The way taken at the junction
      before, which led here, is marked as a dead end, and the robot goes
      back the way it first came into this junction."
     =goal> state decide choice purge north =n east =e south =s west =w
            right-dir =r straight-dir =t left-dir =l back-dir =b
     ==>
     !bind! =d (purge-branch =n =e =s =w =b)
     !bind! =rel (relative-of =d =r =t =l =b)
     =goal> target =rel way =d state go)

  (p detect-loop
     "The only way left was taken in this run: a loop."
     =goal> state decide choice loop back-dir =d
     ==>
     !eval! (mark-loop)
     =goal> target back way =d state go)

  ;; Taking the chosen way: remember it (a new junction chunk for a way not
  ;; taken before), then turn from the left-facing heading to it and go.

  (p take-new-way
     =goal> state go way =abs north =n east =e south =s west =w back-dir =b
     ?imaginal> state free
     !eval! (new-way-p =n =e =s =w =abs)
     ==>
     !eval! (use-junction =n =e =s =w =abs =b)
     +imaginal> isa junction north =n east =e south =s west =w
                turn =abs performance -1
     =goal> state depart)

  (p take-known-way
     =goal> state go way =abs north =n east =e south =s west =w back-dir =b
     !eval! (not (new-way-p =n =e =s =w =abs))
     ==>
     !eval! (use-junction =n =e =s =w =abs =b)
     =goal> state depart)

  (p depart-right
     "Facing left after measuring: the right-hand way is behind."
     =goal> state depart target right right-dir =d counter =c
     ==>
     !bind! =n (+ =c 1)
     +nxt-motor> cmd turn-around direction =d counter =n
     =goal> heading =d counter =n state begin)

  (p depart-straight
     =goal> state depart target straight straight-dir =d counter =c
     ==>
     !bind! =n (+ =c 1)
     +nxt-motor> cmd turn-right direction =d counter =n
     =goal> heading =d counter =n state begin)

  (p depart-left
     =goal> state depart target left
     ==>
     =goal> state begin)

  (p depart-back
     =goal> state depart target back back-dir =d counter =c
     ==>
     !bind! =n (+ =c 1)
     +nxt-motor> cmd turn-left direction =d counter =n
     =goal> heading =d counter =n state begin)

  ;; ------------------------------------------------------------------
  ;; A wall ahead: a curve or a dead end. Look right, then left; follow the
  ;; open one; if neither is open it is a dead end: go back, and mark the
  ;; way taken at the last junction as leading to a dead end.

  (p wall-look-right
     =goal> state wall-right heading =h counter =c
     ?nxt-motor> state free
     ==>
     !bind! =r (right-of =h)
     !bind! =n (+ =c 1)
     +nxt-motor> cmd turn-right direction =r counter =n
     =goal> heading =r counter =n state wall-read-right)

  (p wall-measure-right
     =goal> state wall-read-right
     ?nxt-motor> state free
     ==>
     +nxt-distance> isa obstacle
     =goal> state wall-turn)

  (p curve-right
     =goal> state wall-turn
     =nxt-distance> > distance 40
     ==>
     =goal> state begin)

  (p wall-look-left
     =goal> state wall-turn heading =h counter =c
     =nxt-distance> <= distance 40
     ==>
     !bind! =b (back-of =h)
     !bind! =n (+ =c 1)
     +nxt-motor> cmd turn-around direction =b counter =n
     =goal> heading =b counter =n state wall-left)

  (p wall-measure-left
     =goal> state wall-left
     ?nxt-motor> state free
     ==>
     +nxt-distance> isa obstacle
     =goal> state wall-read-left)

  (p curve-left
     =goal> state wall-read-left
     =nxt-distance> > distance 40
     ==>
     =goal> state begin)

  (p dead-end
     =goal> state wall-read-left heading =h counter =c
     =nxt-distance> <= distance 40
     ==>
     !eval! (mark-dead-end)
     !bind! =l (left-of =h)
     !bind! =n (+ =c 1)
     +nxt-motor> cmd turn-left direction =l counter =n
     =goal> heading =l counter =n state begin)

  ;; ------------------------------------------------------------------
  ;; The goal: rate every junction used in this run (policy iteration),
  ;; then start again from the start, keeping the memory.

  (p store-last-junction
     "The junction chunk still being built goes to memory before rating."
     =goal> state rate
     =imaginal>
     ==>
     -imaginal>)

  (p rate-junctions
     =goal> state rate
     ?imaginal> state free buffer empty
     ==>
     !eval! (rate-run)
     =goal> state distances)

  (p compute-distances
     "With the goal found, the distance of every known junction to the goal,
      from the waypoints' counted steps."
     =goal> state distances steps =st from-north =n from-east =e from-south =s from-west =w
     ==>
     !eval! (goal-distances =n =e =s =w =st)
     =goal> state restart)

  (p no-distances
     "The goal found before any junction: nothing to compute."
     =goal> state distances from-north nil
     ==>
     =goal> state restart)

  (p start-again
     "Back at the start (the host puts the robot there): forget what was
      on the screen and begin the next run."
     =goal> state restart
     ==>
     !bind! =h (restart)
     -visual-location>
     -visual>
     +goal> isa nav state begin heading =h counter 0 steps n0)

  ;; Stopping on a patch: the colour sensor is 4 cm ahead of the axle and
  ;; sees a 24 cm patch 16 cm before the axle reaches its middle (0.64 s at
  ;; 25 cm/s). Seeing and deciding take about 0.2 s; the stopping
  ;; productions take 0.4 s more, so the robot comes to rest near the middle
  ;; of the patch, where turning on the spot keeps it on the corridors'
  ;; centre lines.
  (spp (see-junction see-wall-ahead see-goal) :at 0.4)

  (define-chunks (first-goal isa nav state restart))
  (goal-focus first-goal))
