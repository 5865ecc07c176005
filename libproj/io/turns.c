/* turns.c — frames in flight on several threads kept in order (see
 * io_private.h's wp__turns): a thread that took turn k reads its frame
 * only after turn k − 1's read, and writes to standard output (io.cpp)
 * only once turn k − 1 is done; a failed turn cancels every later one
 * (their reads and writes refused, their ends moving nothing), so the
 * output is what one frame after another would give.
 */
#include "io/io_private.h"

#include <limits.h>

void wp__turns_init(wp__turns *s)
{
    pthread_mutex_init(&s->lock, NULL);
    pthread_cond_init(&s->moved, NULL);
    s->read_next = s->done_next = 0;
    s->cancel_at = LONG_MAX;
}

void wp__turns_destroy(wp__turns *s)
{
    pthread_mutex_destroy(&s->lock);
    pthread_cond_destroy(&s->moved);
}

static _Thread_local wp__turns *turn_of;
static _Thread_local long turn = -1;

void wp__turn_take(wp__turns *s, long k)
{
    turn_of = s;
    turn = k;
}

bool wp__turn_wait_read(wp__turns *s)
{
    if (turn_of != s)
        return true;
    pthread_mutex_lock(&s->lock);
    while (s->read_next < turn && turn <= s->cancel_at)
        pthread_cond_wait(&s->moved, &s->lock);
    bool go = turn <= s->cancel_at;
    pthread_mutex_unlock(&s->lock);
    return go;
}

/* A failed turn cancels the turns after it, and waits (s->lock held) for
 * the frames before it to finish first: a tool may end at once on the
 * error. */
static void cancel_after(wp__turns *s, bool failed)
{
    if (!failed)
        return;
    if (turn < s->cancel_at)
        s->cancel_at = turn;
    while (s->done_next < turn)
        pthread_cond_wait(&s->moved, &s->lock);
}

void wp__turn_read_done(wp__turns *s, bool failed)
{
    if (turn_of != s)
        return;
    pthread_mutex_lock(&s->lock);
    cancel_after(s, failed);
    if (s->read_next < turn + 1 && turn <= s->cancel_at)
        s->read_next = turn + 1;
    pthread_cond_broadcast(&s->moved);
    pthread_mutex_unlock(&s->lock);
}

void wp__turn_done(wp__turns *s, bool failed)
{
    if (turn_of != s)
        return;
    pthread_mutex_lock(&s->lock);
    cancel_after(s, failed);
    while (s->done_next < turn && turn <= s->cancel_at)
        pthread_cond_wait(&s->moved, &s->lock);
    if (turn <= s->cancel_at) { /* a cancelled turn moves nothing */
        if (s->done_next < turn + 1)
            s->done_next = turn + 1;
        if (s->read_next < turn + 1)
            s->read_next = turn + 1;
    }
    pthread_cond_broadcast(&s->moved);
    pthread_mutex_unlock(&s->lock);
    turn_of = NULL;
    turn = -1;
}

bool wp__turn_write(void)
{
    wp__turns *s = turn_of;
    if (!s)
        return true;
    pthread_mutex_lock(&s->lock);
    while (s->done_next < turn && turn <= s->cancel_at)
        pthread_cond_wait(&s->moved, &s->lock);
    bool go = turn <= s->cancel_at;
    pthread_mutex_unlock(&s->lock);
    return go;
}

